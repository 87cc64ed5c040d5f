// The files of the program binary cache (include/pointjet/kernel_cache.hpp): what a
// binary was built from, its file format and where the files are.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

namespace pointjet::detail {

// What a binary was built from, as one line: device, its driver and platform versions,
// the build options and a 128-bit hash of the kernel sources. A file is used only when its
// line equals the line of the program wanted, so a binary of another device, driver,
// source or option set is never loaded.
std::string program_identity(const std::string& device_name, const std::string& device_version,
                             const std::string& driver_version, const std::string& platform_version,
                             const std::vector<std::string>& sources, const std::string& options);

// The file name of a program: its family's stem and a hash of its identity, e.g.
// "jets-0123456789abcdef.pjbin".
std::string program_file_name(const std::string& family, const std::string& identity);

// A file: a magic line, the identity line, the binary's size and hash, then the binary.
std::string encode_program_file(const std::string& identity, const std::string& binary);
// The binary of a file's contents, or "" with *why set (another identity, a size or hash
// that does not match: truncated, corrupt or foreign).
std::string decode_program_file(const std::string& contents, const std::string& identity,
                                std::string* why);

// Reads dir/name; "" with *why set when it is absent or unreadable (absent: *why = "").
std::string read_cache_file(const std::string& dir, const std::string& name, std::string* why);

// How many files of `family` other than `name` dir holds (binaries of another device,
// driver, source or option set: stale or built elsewhere).
std::size_t other_program_files(const std::string& dir, const std::string& family,
                                const std::string& name);

// The folders to read (include/pointjet/kernel_cache.hpp), "" entries left out.
std::vector<std::string> program_cache_read_dirs();
bool program_cache_reading();

// Sends a message to the kernel cache's log (set_kernel_cache_log), once per message.
void kernel_cache_note(const std::string& message);

// 64-bit FNV-1a of `text` from `seed` (two seeds give the 128 bits of a source hash).
std::uint64_t fnv1a64(const std::string& text, std::uint64_t seed = 0xcbf29ce484222325ull);

}  // namespace pointjet::detail
