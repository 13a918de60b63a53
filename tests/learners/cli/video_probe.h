// What the video tests ask of the system: whether ffmpeg and ffprobe are on PATH, and the first
// video stream's facts as ffprobe reports them (codec, size, pixel format, rate, decoded frames).
#pragma once
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

namespace video_probe {

inline bool have_ffmpeg() {
  const auto on_path = [](const char* tool) {
    return std::system((std::string("command -v ") + tool + " >/dev/null 2>&1").c_str()) == 0;
  };
  return on_path("ffmpeg") && on_path("ffprobe");
}

// stdout of a shell command.
inline std::string capture(const std::string& command) {
  std::string out;
  if (std::FILE* p = ::popen(command.c_str(), "r")) {
    char buf[512];
    while (std::fgets(buf, sizeof buf, p)) out += buf;
    ::pclose(p);
  }
  return out;
}

// key=value of `ffprobe -show_entries stream=codec_name,width,height,pix_fmt,nb_read_frames,r_frame_rate`
// for the first video stream (empty when ffprobe cannot read the file).
inline std::map<std::string, std::string> probe(const std::string& file) {
  std::map<std::string, std::string> kv;
  const std::string text = capture(
      "ffprobe -v error -select_streams v:0 -count_frames -show_entries "
      "stream=codec_name,width,height,pix_fmt,nb_read_frames,r_frame_rate -of default=nw=1 '" +
      file + "'");
  std::size_t start = 0;
  while (start < text.size()) {
    const auto end = text.find('\n', start);
    const std::string line = text.substr(start, end - start);
    if (const auto eq = line.find('='); eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 1);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return kv;
}

}  // namespace video_probe
