"""Parameters: the reader and its errors, the descriptions, the namespace rules."""
