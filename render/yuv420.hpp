#pragma once
// RGBA frames as ffmpeg's yuv420p (planar Y, then U = Cb and V = Cr at half resolution in each
// direction), for the MP4 and WebM pipes: converted here, on the writer's thread, the encoder
// receives a frame of 1.5 bytes a pixel instead of 4 and converts nothing (issue 17: ffmpeg's
// own RGBA to YUV conversion was a third of its one encoding thread's time). The colour
// matrix is ffmpeg's default for rgba -> yuv420p: ITU-R BT.601 in limited ("TV") range, Y in
// 16..235, Cb and Cr in 16..240 (Y within one level of ffmpeg's). Chroma is the mean of each
// 2 x 2 block (the last row or column of an odd size repeated), where ffmpeg's scaler filters
// over more pixels: within one level of it on smooth images, up to 21 on random pixels (a
// reviewer's measurement); the movie's PSNR against the frames is the same (docs/results/
// performance.md). Alpha is ignored (the frames are opaque).
#include <cstdint>
#include <cstddef>

namespace efgsim::render {

// Bytes of a w x h yuv420p frame: w h + 2 ceil(w/2) ceil(h/2).
std::size_t yuv420Size(int w, int h);

// rgba: w x h, 4 bytes a pixel, the bottom row first (as OpenGL reads it); out: yuv420Size(w,
// h) bytes, top row first (as ffmpeg's rawvideo expects).
void rgbaToYuv420(const std::uint8_t* rgba, int w, int h, std::uint8_t* out);

}  // namespace efgsim::render
