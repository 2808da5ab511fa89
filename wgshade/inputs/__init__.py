"""Loading an input as `wgshade render` would: the flags, the loading itself and the cache of
loaded files."""
