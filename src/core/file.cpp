#include "core/file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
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

std::string readTextFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path, "", std::string("cannot read: ") + std::strerror(errno));
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw InputError(path, "", "read error");
  return text.str();
}

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  const fs::path target(path);
  std::error_code ec;
  if (path.empty()) cannotWrite(path, "no file name");
  if (fs::is_directory(target, ec)) cannotWrite(path, "it is a directory");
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

}  // namespace baustelle
