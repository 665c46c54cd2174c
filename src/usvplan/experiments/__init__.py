"""The paper's experiments, reproduced by ``usvplan reproduce``."""
