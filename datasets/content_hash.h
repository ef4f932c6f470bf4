// Content hashes that tie every output JSON to the exact input bytes.
//
// FNV-1a, 64 bit (Fowler, Noll, Vo; offset basis 0xcbf29ce484222325, prime
// 0x100000001b3; IETF draft-eastlake-fnv). Not cryptographic: it identifies
// which file a result came from, it does not defend against tampering.
// Known value: Fnv1a64("a") == 0xaf63dc4c8601ec8c.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace ankletune::datasets {

uint64_t Fnv1a64(std::string_view bytes);
// 16 lower-case hex digits.
std::string Fnv1a64Hex(std::string_view bytes);
// Fnv1a64Hex of the whole file; throws InputError naming the path if unreadable.
std::string HashFileFnv1a64(const std::filesystem::path& path);

}  // namespace ankletune::datasets
