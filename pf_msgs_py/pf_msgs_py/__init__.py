"""Message schemas of the Programming-by-Feedback suite, their JSON codec and validation."""
