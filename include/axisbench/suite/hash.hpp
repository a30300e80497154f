#pragma once
// What identifies a suite's files: the sha256 of their bytes (the suite file's, the manifest's,
// each task file's and each reference frame's, recorded when frozen and checked when loaded).

#include <filesystem>
#include <string>

namespace axisbench::suite {

// The hex sha256 of `bytes` / of a file's bytes.
std::string Sha256Hex(const std::string& bytes);
std::string FileSha256(const std::filesystem::path& path);

// A file's bytes, as hashed. Throws InputError naming the file if it cannot be read.
std::string ReadFileBytes(const std::filesystem::path& path);

}  // namespace axisbench::suite
