#include "m2r/topology/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cstring>

#include "m2r/topology/errors.hpp"

namespace m2r {

namespace {

std::string mib(std::size_t bytes) { return std::to_string(bytes >> 20) + " MiB"; }

struct Fd {
  int fd = -1;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::string readInputFile(const std::string& path, const std::string& what, std::size_t max_bytes) {
  if (path.empty()) throw InputError("expected the path of the " + what + ", got an empty one");
  // O_NONBLOCK: opening a FIFO without a writer returns at once instead of waiting; the fstat below then
  // refuses it (and every other thing that is not a regular file) before anything is read.
  Fd f;
  f.fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (f.fd < 0) throw InputError(path, 0, "cannot read the " + what + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) throw InputError(path, 0, "cannot read the " + what + ": " + std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw InputError(path, 0, "is a directory, expected the " + what);
  if (!S_ISREG(st.st_mode))
    throw InputError(path, 0, std::string("is a ") +
                                  (S_ISFIFO(st.st_mode) ? "FIFO (named pipe)"
                                   : S_ISCHR(st.st_mode) ? "character device"
                                   : S_ISBLK(st.st_mode) ? "block device"
                                   : S_ISSOCK(st.st_mode) ? "socket"
                                                          : "special file") +
                                  ", expected the " + what + " as a regular file");
  if (static_cast<std::size_t>(st.st_size) > max_bytes)
    throw InputError(path, 0, "the " + what + " has " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                                  mib(max_bytes) + " (docs/assembly-format.md, \"Limits\")");
  // Back to blocking reads: a regular file never blocks, and EAGAIN must not end the loop early.
  ::fcntl(f.fd, F_SETFL, ::fcntl(f.fd, F_GETFL) & ~O_NONBLOCK);
  std::string text;
  text.resize(static_cast<std::size_t>(st.st_size));
  std::size_t got = 0;
  for (;;) {
    if (got == text.size()) {
      if (text.size() >= max_bytes + 1) break;
      text.resize(std::min(max_bytes + 1, text.size() + 65536));  // the file grew since fstat
    }
    const ssize_t n = ::read(f.fd, text.data() + got, text.size() - got);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw InputError(path, 0, "cannot read the " + what + ": " + std::strerror(errno));
    }
    if (n == 0) break;
    got += static_cast<std::size_t>(n);
  }
  if (got > max_bytes)
    throw InputError(path, 0, "the " + what + " has more than the limit of " + mib(max_bytes) +
                                  " (docs/assembly-format.md, \"Limits\")");
  text.resize(got);
  return text;
}

}  // namespace m2r
