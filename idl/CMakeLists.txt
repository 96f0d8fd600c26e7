# message types from IDL (being written)
