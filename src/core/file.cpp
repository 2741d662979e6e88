#include "core/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>
#include <streambuf>

#include <fmt/format.h>

#include "core/error.hpp"

namespace baustelle {

namespace {

namespace fs = std::filesystem;

[[noreturn]] void cannotWrite(const std::string& path, const std::string& reason) {
  throw InputError(path, "", "cannot write: " + reason);
}

/// "a character device" etc. for a file that is not regular.
const char* fileKind(mode_t mode) {
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

/// "16 MiB" (or bytes when not a whole number of MiB).
std::string byteSize(std::size_t bytes) {
  if (bytes % limits::kMiB == 0) return fmt::format("{} MiB", bytes / limits::kMiB);
  return fmt::format("{} bytes", bytes);
}

/// ".NAME.tmp" (the prefix of every temporary file of path) and this process's own.
std::string tempPrefix(const fs::path& target) {
  return fmt::format(".{}.tmp", target.filename().string());
}

/// Removes ".NAME.tmp<pid>" beside target when process pid no longer runs: what a writer killed
/// between writing and renaming left behind.
void removeStaleTemps(const fs::path& target) {
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string prefix = tempPrefix(target);
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string pid = name.substr(prefix.size());
    if (pid.find_first_not_of("0123456789") != std::string::npos) continue;
    if (fs::exists(fs::path("/proc") / pid)) continue;
    std::error_code ignored;
    fs::remove(it->path(), ignored);
  }
}

/// An output stream on a file descriptor, so that the bytes can be fsync'ed before the rename.
class FdBuffer final : public std::streambuf {
 public:
  explicit FdBuffer(int fd) : fd_(fd) { setp(buffer_, buffer_ + sizeof buffer_); }
  bool failed() const { return errno_ != 0; }
  int error() const { return errno_; }
  int sync() override { return flushBuffer() ? 0 : -1; }
  /// Writes n bytes unbuffered (after what is buffered was flushed).
  bool writeAll(const char* s, std::size_t n) {
    while (n > 0 && errno_ == 0) {
      const ssize_t w = ::write(fd_, s, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        errno_ = errno;
        return false;
      }
      s += w;
      n -= static_cast<std::size_t>(w);
    }
    return errno_ == 0;
  }

 protected:
  int_type overflow(int_type c) override {
    if (!flushBuffer()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    if (n >= static_cast<std::streamsize>(sizeof buffer_)) {
      if (!flushBuffer() || !writeAll(s, static_cast<std::size_t>(n))) return 0;
      return n;
    }
    return std::streambuf::xsputn(s, n);
  }

 private:
  bool flushBuffer() {
    const bool ok = writeAll(pbase(), static_cast<std::size_t>(pptr() - pbase()));
    setp(buffer_, buffer_ + sizeof buffer_);
    return ok;
  }
  int fd_;
  int errno_ = 0;
  char buffer_[1 << 16];
};

}  // namespace

std::string readTextFile(const std::string& path, std::size_t max_bytes) {
  auto fail = [&](const std::string& reason) -> void {
    throw InputError(path, "", "cannot read: " + reason);
  };
  if (path.empty()) fail("no file name");
  // O_NONBLOCK: opening a FIFO that has no writer returns at once (and is then refused).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK | O_NOCTTY);
  if (fd < 0) fail(std::strerror(errno));
  struct Closer {
    int fd;
    ~Closer() { ::close(fd); }
  } closer{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) fail(std::strerror(errno));
  if (S_ISDIR(st.st_mode)) fail("it is a directory");
  if (!S_ISREG(st.st_mode))
    fail(fmt::format("not a regular file (it is {})", fileKind(st.st_mode)));
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    fail(fmt::format("{} bytes, more than the limit of {} for this kind of file",
                     static_cast<std::uintmax_t>(st.st_size), byteSize(max_bytes)));
  std::string text;
  text.resize(static_cast<std::size_t>(st.st_size));
  std::size_t used = 0;
  // The file may grow while it is read (a plan's journal is appended to while a run goes on):
  // read until the end, refusing more than max_bytes.
  for (;;) {
    if (used == text.size()) {
      if (text.size() > max_bytes) fail(fmt::format("more than {}", byteSize(max_bytes)));
      text.resize(std::max<std::size_t>(text.size() * 2, 4096));
    }
    const ssize_t got = ::read(fd, text.data() + used, text.size() - used);
    if (got < 0) {
      if (errno == EINTR) continue;
      fail(std::strerror(errno));
    }
    if (got == 0) break;
    used += static_cast<std::size_t>(got);
  }
  if (used > max_bytes) fail(fmt::format("more than {}", byteSize(max_bytes)));
  text.resize(used);
  return text;
}

std::optional<std::string> pathBelow(const std::string& relative) {
  const fs::path p = fs::path(relative).lexically_normal();
  if (relative.empty() || p.empty() || p.is_absolute() || p.has_root_name() || p == ".")
    return std::nullopt;
  if (*p.begin() == "..") return std::nullopt;
  return p.string();
}

bool isInsideFolder(const std::string& path, const std::string& folder) {
  std::error_code ec;
  const fs::path cwd = fs::current_path(ec);
  if (ec) return false;
  const fs::path p = (cwd / path).lexically_normal();
  fs::path f = (cwd / (folder.empty() ? "." : folder)).lexically_normal();
  if (f.has_filename() == false && f != f.root_path()) f = f.parent_path();  // "dir/" -> "dir"
  const fs::path rel = p.lexically_relative(f);
  return !rel.empty() && *rel.begin() != "..";
}

void requireWritable(const std::string& path) {
  const fs::path target(path);
  std::error_code ec;
  if (path.empty()) cannotWrite(path, "no file name");
  if (fs::is_directory(target, ec)) cannotWrite(path, "it is a directory");
  // The rename would replace a device or a FIFO (/dev/null) by a regular file.
  if (struct stat st{}; ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    cannotWrite(path, fmt::format("not a regular file (it is {})", fileKind(st.st_mode)));
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) cannotWrite(path, "no such folder");
}

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const fs::path target(path);
  std::error_code ec;
  requireWritable(path);
  removeStaleTemps(target);
  const fs::path temp = (target.has_parent_path() ? target.parent_path() : fs::path(".")) /
                        fmt::format("{}{}", tempPrefix(target), ::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) cannotWrite(path, std::strerror(errno));
  auto discard = [&] {
    ::close(fd);
    std::error_code ignored;
    fs::remove(temp, ignored);
  };
  FdBuffer buffer(fd);
  try {
    std::ostream out(&buffer);
    write(out);
    out.flush();
  } catch (...) {
    discard();
    throw;
  }
  if (buffer.failed()) {
    const int e = buffer.error();
    discard();
    cannotWrite(path, std::strerror(e));
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    discard();
    cannotWrite(path, std::strerror(e));
  }
  if (::close(fd) != 0) {
    const int e = errno;
    std::error_code ignored;
    fs::remove(temp, ignored);
    cannotWrite(path, std::strerror(e));
  }
  fs::rename(temp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    cannotWrite(path, ec.message());
  }
}

void writeFileAtomically(const std::string& path, std::string_view bytes) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  });
}

void appendToFile(const std::string& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) cannotWrite(path, std::strerror(errno));
  FdBuffer buffer(fd);
  if (!buffer.writeAll(bytes.data(), bytes.size()) || ::fdatasync(fd) != 0) {
    const int e = buffer.failed() ? buffer.error() : errno;
    ::close(fd);
    cannotWrite(path, std::strerror(e));
  }
  if (::close(fd) != 0) cannotWrite(path, std::strerror(errno));
}

void removeFile(const std::string& path) {
  std::error_code ec;
  fs::remove(path, ec);
  if (ec) throw InputError(path, "", "cannot remove: " + ec.message());
}

}  // namespace baustelle
