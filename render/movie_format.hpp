#pragma once
// The movie formats `efgsim render -o NAME` writes, chosen by NAME's extension: what ffmpeg is
// asked for (muxer, encoder, its options) and whether the ffmpeg found on PATH has the encoder.
// PNG frames (a directory) are not a movie format: they are written by libpng (image_output).
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace efgsim::render {

enum class MovieFormat { Mp4, WebM, Gif };

struct MovieFormatInfo {
  MovieFormat format;
  const char* extension;  // ".mp4", lower case
  const char* muxer;      // ffmpeg's -f
  const char* encoder;    // ffmpeg's -c:v, as `ffmpeg -encoders` lists it
  const char* what;       // for messages: ".mp4 (H.264)"
  bool evenSize;          // the encoder needs an even width and height (yuv420p in libx264)
};

const MovieFormatInfo& movieFormatInfo(MovieFormat f);
// The movie format of a file name's extension (case-insensitive), or none.
std::optional<MovieFormat> movieFormatOf(std::string_view extension);
// What render -o accepts, for messages: ".mp4 (H.264), .webm (VP9), .gif, ...".
std::string acceptedOutputs();

// ffmpeg's arguments after the raw RGBA input, up to the output name: the encoder and its
// options (GIF: a palette computed from all the frames, palettegen/paletteuse) and the muxer.
std::vector<std::string> encodeArguments(MovieFormat f);

// Runs `ffmpeg -hide_banner -encoders` (an argument vector, posix_spawn) and says whether it
// lists `encoder`; throws RenderError if ffmpeg cannot be started or fails.
bool ffmpegHasEncoder(const std::string& ffmpeg, const std::string& encoder);

}  // namespace efgsim::render
