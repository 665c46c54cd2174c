"""Local control: the Dynamic Window Approach as a sampler plus critics."""
