#include "apnav/files.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>

#include "apnav/error.hpp"

namespace apnav {
namespace fs = std::filesystem;

namespace {
std::string size_text(std::uintmax_t bytes) {
  if (bytes >= (1u << 20)) return fmt::format("{:.1f} MiB", static_cast<double>(bytes) / (1u << 20));
  return fmt::format("{} bytes", bytes);
}
}  // namespace

std::string read_whole_file(const fs::path& path, std::uintmax_t max_bytes, std::string_view what,
                            std::string& text) {
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) return fmt::format("{}: {} not found", path.string(), what);
  if (fs::is_directory(st)) return fmt::format("{}: is a directory, expected a {}", path.string(), what);
  // Devices and pipes (/dev/zero, /dev/stdin) have no size to check and may never end.
  if (!fs::is_regular_file(st))
    return fmt::format("{}: not a regular file; a {} must be a file on disk", path.string(), what);
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) return fmt::format("{}: {} cannot be read ({})", path.string(), what, ec.message());
  if (size > max_bytes)
    return fmt::format("{}: {} is {}; apnav reads {}s of at most {}", path.string(), what, size_text(size), what,
                       size_text(max_bytes));
  std::ifstream in(path, std::ios::binary);
  if (!in) return fmt::format("{}: {} cannot be read", path.string(), what);
  text.resize(size);
  in.read(text.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size)
    return fmt::format("{}: {} cannot be read (it changed while it was read?)", path.string(), what);
  return {};
}

std::string xml_nesting_problem(std::string_view s, int max_depth) {
  int depth = 0;
  std::size_t i = 0;
  auto skip_past = [&](std::string_view end) {
    const std::size_t at = s.find(end, i);
    i = at == std::string_view::npos ? s.size() : at + end.size();
  };
  while ((i = s.find('<', i)) != std::string_view::npos) {
    const std::string_view rest = s.substr(i);
    if (rest.starts_with("<!--")) { skip_past("-->"); continue; }
    if (rest.starts_with("<![CDATA[")) { skip_past("]]>"); continue; }
    if (rest.starts_with("<?")) { skip_past("?>"); continue; }
    if (rest.starts_with("<!")) { skip_past(">"); continue; }
    const bool closing = rest.starts_with("</");
    // The tag's end, stepping over quoted attribute values (which may hold '>').
    std::size_t j = i + 1;
    char quote = 0;
    for (; j < s.size(); ++j) {
      if (quote != 0) {
        if (s[j] == quote) quote = 0;
      } else if (s[j] == '"' || s[j] == '\'') {
        quote = s[j];
      } else if (s[j] == '>') {
        break;
      }
    }
    const bool self_closing = j < s.size() && j > i + 1 && s[j - 1] == '/';
    if (closing) depth = std::max(0, depth - 1);
    else if (!self_closing && ++depth > max_depth) {
      const auto line = 1 + std::count(s.begin(), s.begin() + static_cast<std::ptrdiff_t>(i), '\n');
      return fmt::format("line {}: elements nested {} deep; apnav reads XML nested at most {} deep", line, depth,
                         max_depth);
    }
    i = j;
  }
  return {};
}

void write_file_atomically(const fs::path& file, std::string_view bytes) {
  const std::string tmp = file.string() + ".tmp";
  auto fail = [&](const char* doing, int err) {
    ::unlink(tmp.c_str());
    throw Error(fmt::format("{}: cannot {} ({}); the previous file, if any, is left as it was", file.string(), doing,
                            std::strerror(err)));
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) {
    const int err = errno;
    throw Error(fmt::format("{}: cannot write ({}{})", file.string(), std::strerror(err),
                            err == EACCES || err == EROFS ? "; is the directory read-only?" : ""));
  }
  for (std::size_t done = 0; done < bytes.size();) {
    const ::ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int err = n < 0 ? errno : ENOSPC;
      ::close(fd);
      fail("write", err);
    }
    done += static_cast<std::size_t>(n);
  }
  // A full disk may only show at fsync or close (delayed allocation).
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail("write", err);
  }
  if (::close(fd) != 0) fail("write", errno);
  if (::rename(tmp.c_str(), file.c_str()) != 0) fail("replace", errno);
}

void make_directories(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(fmt::format("{}: cannot create the directory ({})", dir.string(), ec.message()));
  if (!fs::is_directory(dir, ec)) throw Error(fmt::format("{}: exists and is not a directory", dir.string()));
}

}  // namespace apnav
