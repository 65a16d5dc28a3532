// Reading a small text file whole, for the programs' configuration and calibration files (not
// the control path): only a regular file, since a FIFO or a device would block or never end,
// and only up to a bound, since such files are a few kilobytes.
#pragma once

#include <cstddef>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>
#include <utility>

namespace ibvs {

/// The largest file read_text_file reads: 1 MiB.
inline constexpr std::size_t kMaxTextFileBytes = std::size_t(1) << 20;

/// The text of a file, or why there is none (`error` names the path).
struct TextFile {
  std::string text;
  std::string error;

  bool ok() const { return error.empty(); }
};

/// Reads `path` whole: a regular file of at most kMaxTextFileBytes.
inline TextFile read_text_file(const std::string& path) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec) return {{}, "cannot read " + path + ": " + ec.message()};
  if (!std::filesystem::is_regular_file(status)) return {{}, path + " is not a regular file"};
  std::ifstream in(path, std::ios::binary);
  if (!in) return {{}, "cannot read " + path};
  std::string text(kMaxTextFileBytes + 1, '\0');
  in.read(text.data(), std::streamsize(text.size()));
  if (in.bad()) return {{}, "cannot read " + path};
  text.resize(std::size_t(in.gcount()));
  if (text.size() > kMaxTextFileBytes) return {{}, path + " is larger than 1 MiB"};
  return {std::move(text), {}};
}

}  // namespace ibvs
