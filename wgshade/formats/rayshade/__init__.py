"""Rayshade's scene language read: its tokens, its vocabulary, and the parser of its statements
(wgshade.formats.rayfile loads a file with it)."""
