#pragma once
// Small file helpers shared by the readers; all throw InputError naming the file.
#include "drivers/io/input_error.hpp"

#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace galibr::drivers {

std::string read_text_file(const std::filesystem::path& path);
std::vector<std::uint8_t> read_binary_file(const std::filesystem::path& path);
// Reads the whole file into `buffer` (resized to the file's size; its capacity is reused, so reading
// many files of similar size through one buffer costs no new memory after the first).
void read_file_into(const std::filesystem::path& path, std::vector<std::uint8_t>& buffer);
// Calls on_line(text, number) for every line of a text file that is not blank, with the text
// trimmed of surrounding whitespace and number counted from 1 over all lines (for error messages).
void for_each_text_line(const std::filesystem::path& path,
                        const std::function<void(const std::string& text, int number)>& on_line);
// Writes via a temporary file + fsync + rename so readers never see a half-written file.
void write_file_atomic(const std::filesystem::path& path, const std::string& contents);

}  // namespace galibr::drivers
