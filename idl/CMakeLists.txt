# IDL generation: see issue 2 (being written)
