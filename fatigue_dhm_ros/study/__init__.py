"""Population studies: the study runner (an application beside the tools)."""
