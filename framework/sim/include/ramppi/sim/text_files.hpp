// Output files of runs and studies: JSON fragments, and whole files written atomically.
#pragma once
#include <filesystem>
#include <string>
#include <vector>

namespace ramppi {

// "[1.5, 2, ...]", each value with 5 significant digits.
std::string json_floats(const std::vector<float>& v);
// The body of a JSON string: quotes, backslashes and control characters escaped.
std::string json_escape(const std::string& v);

// The whole file; empty when it cannot be read.
std::string read_text(const std::filesystem::path& p);
// Writes `text` to p.tmp and renames it to p: a reader sees the old file or the whole new one.
// Throws std::runtime_error naming the file when it cannot be written.
void write_text(const std::filesystem::path& p, const std::string& text);

}  // namespace ramppi
