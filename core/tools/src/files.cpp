#include "cropnav/tools/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>
#include <system_error>
#include <vector>

namespace fs = std::filesystem;

namespace cropnav::tools {
namespace {

[[noreturn]] void fail(const fs::path& path, const std::string& why) {
  throw OutputError("cannot write '" + path.string() + "': " + why);
}

std::string os_error(int error_number) { return std::strerror(error_number); }

/// Writes all of `bytes` to `fd` (short writes and EINTR retried); the errno of the failure,
/// or 0.
int write_all(int fd, std::string_view bytes) {
  size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    done += static_cast<size_t>(n);
  }
  return 0;
}

/// fsync of a folder, so a rename in it survives a crash; ignores file systems that refuse it.
void sync_folder(const fs::path& dir, const fs::path& for_path) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  const int result = ::fsync(fd);
  const int error_number = errno;
  ::close(fd);
  if (result != 0 && error_number != EINVAL && error_number != EROFS)
    fail(for_path, "fsync of its folder: " + os_error(error_number));
}

/// A FIFO, terminal or device at `path`: written in place (renaming over it would replace it).
bool is_special_target(const fs::path& path) {
  struct stat st {};
  return ::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode);
}

void write_in_place(const fs::path& path, std::string_view bytes) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) fail(path, os_error(errno));
  const int error_number = write_all(fd, bytes);
  if (::close(fd) != 0 && error_number == 0) fail(path, os_error(errno));
  if (error_number != 0) fail(path, os_error(error_number));
}

}  // namespace

fs::path temporary_name_for(const fs::path& path) {
  static std::atomic<unsigned> counter{0};
  std::string name(".");
  name.append(path.stem().string())
      .append(".tmp-")
      .append(std::to_string(::getpid()))
      .append("-")
      .append(std::to_string(counter++))
      .append(path.extension().string());
  return path.parent_path() / name;
}

void commit_file(const fs::path& written, const fs::path& path, Durability durability) {
  std::error_code ignored;
  if (durability == Durability::kDurable) {
    const int fd = ::open(written.c_str(), O_RDONLY | O_CLOEXEC);
    const int result = fd < 0 ? -1 : ::fsync(fd);
    const int error_number = errno;
    if (fd >= 0) ::close(fd);
    if (result != 0) {
      fs::remove(written, ignored);
      fs::remove(path, ignored);
      fail(path, "fsync: " + os_error(error_number));
    }
  }
  if (::rename(written.c_str(), path.c_str()) != 0) {
    const int error_number = errno;
    fs::remove(written, ignored);
    fail(path, os_error(error_number));
  }
  if (durability == Durability::kDurable) sync_folder(path.parent_path(), path);
}

void write_text_file(const fs::path& path, std::string_view bytes, Durability durability) {
  if (is_special_target(path)) {
    write_in_place(path, bytes);
    return;
  }
  const fs::path temporary = temporary_name_for(path);
  std::error_code ignored;
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int error_number = errno;
    fs::remove(path, ignored);
    fail(path, os_error(error_number));
  }
  int error_number = write_all(fd, bytes);
  if (error_number == 0 && durability == Durability::kDurable && ::fsync(fd) != 0)
    error_number = errno;
  // close() is where NFS and some full file systems report a failed write.
  if (::close(fd) != 0 && error_number == 0) error_number = errno;
  if (error_number != 0) {
    fs::remove(temporary, ignored);
    fs::remove(path, ignored);
    fail(path, os_error(error_number));
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0) {
    error_number = errno;
    fs::remove(temporary, ignored);
    fs::remove(path, ignored);
    fail(path, os_error(error_number));
  }
  if (durability == Durability::kDurable) sync_folder(path.parent_path(), path);
}

void write_image_file(const fs::path& path, const cv::Mat& image) {
  std::vector<unsigned char> bytes;
  bool encoded = false;
  try {
    encoded = !image.empty() && cv::imencode(path.extension().string(), image, bytes);
  } catch (const cv::Exception& e) {
    fail(path, std::string("cannot encode the image: ") + e.what());
  }
  if (!encoded) fail(path, "cannot encode the image as '" + path.extension().string() + "'");
  write_text_file(path,
                  std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
}

std::optional<std::string> read_text_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) return std::nullopt;
  return buffer.str();
}

}  // namespace cropnav::tools
