"""The usvplan command line."""
