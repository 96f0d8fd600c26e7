# runtime (being written)
