// FNV-1a 64: the logger's file checksum and the reference fingerprint.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>

namespace ffrig::rig {

/// FNV-1a 64 of a byte range (the logger's file checksum and the reference fingerprint).
std::uint64_t fnv1a64(const void* data, std::size_t size,
                      std::uint64_t h = 14695981039346656037ull);
std::string hex64(std::uint64_t v);
/// hex64 of the FNV-1a 64 of a file's bytes ("" if it cannot be read).
std::string file_fnv1a64(const std::string& path);

}  // namespace ffrig::rig
