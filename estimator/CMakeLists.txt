pivot_add_subfolders()
