//! interface pixel_runs, default pixel_words
// The passes over the covered runs that light nothing: the background painted and lit colours
// encoded a pixel at a time (pixel_words.wgsl), or 4 at a time where every row of the tile is
// whole quads of pixels (pixel_quads.wgsl).
//! fn paint_pixels(first: u32, end: u32, value: u32)
//! fn encode_lit_pixels(start: vec2u, lane: u32, divisor: f32)
