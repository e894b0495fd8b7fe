#include "drivers/io/text_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace galibr::drivers {

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path.string(), "cannot open for reading (" + std::string(std::strerror(errno)) + ")");
  // One read into a buffer of the file's size (no stream growth, no second copy).
  const std::streamoff size = in.tellg();
  if (size > 0) {
    std::string out(static_cast<std::size_t>(size), '\0');
    in.seekg(0);
    if (in.read(out.data(), size) && in.gcount() == size && in.peek() == std::char_traits<char>::eof()) return out;
    in.clear();
  }
  // Not a regular file of known size (or it changed while read): read it as a stream.
  in.seekg(0);
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw InputError(path.string(), "read error (" + std::string(std::strerror(errno)) + ")");
  return ss.str();
}

void read_file_into(const std::filesystem::path& path, std::vector<std::uint8_t>& buffer) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) throw InputError(path.string(), "cannot open for reading (" + std::string(std::strerror(errno)) + ")");
  const std::streamoff size = in.tellg();
  if (size >= 0) {
    buffer.resize(static_cast<std::size_t>(size));
    in.seekg(0);
    if (size == 0 || (in.read(reinterpret_cast<char*>(buffer.data()), size) && in.gcount() == size &&
                      in.peek() == std::char_traits<char>::eof()))
      return;
  }
  const std::string s = read_text_file(path);  // not a regular file of known size: as a stream
  buffer.assign(s.begin(), s.end());
}

std::vector<std::uint8_t> read_binary_file(const std::filesystem::path& path) {
  std::vector<std::uint8_t> bytes;
  read_file_into(path, bytes);
  return bytes;
}

void for_each_text_line(const std::filesystem::path& path,
                        const std::function<void(const std::string& text, int number)>& on_line) {
  std::istringstream lines(read_text_file(path));
  std::string line;
  int number = 0;
  while (std::getline(lines, line)) {
    ++number;
    const auto b = line.find_first_not_of(" \t\r\n");
    if (b == std::string::npos) continue;
    const auto e = line.find_last_not_of(" \t\r\n");
    on_line(line.substr(b, e - b + 1), number);
  }
}

void write_file_atomic(const std::filesystem::path& path, const std::string& contents) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError(tmp.string(), "cannot create (" + std::string(std::strerror(errno)) + ")");
  std::size_t done = 0;
  while (done < contents.size()) {
    const ssize_t n = ::write(fd, contents.data() + done, contents.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string err = std::strerror(errno);
      ::close(fd);
      ::unlink(tmp.c_str());
      throw InputError(tmp.string(), "write failed (" + err + ")");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    ::unlink(tmp.c_str());
    throw InputError(tmp.string(), "fsync/close failed");
  }
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string err = std::strerror(errno);
    ::unlink(tmp.c_str());
    throw InputError(path.string(), "rename failed (" + err + ")");
  }
  // Make the rename durable.
  const std::filesystem::path dir = path.has_parent_path() ? path.parent_path() : std::filesystem::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace galibr::drivers
