# vacgrasp CLI (being written)
