#include "protocol/formats/binary_file.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "protocol/format_error.hpp"

namespace emalive::protocol::detail {

namespace {
constexpr std::size_t kBufferBytes = 256 * 1024;
}

BinaryFileReader::BinaryFileReader(const std::string& path) : path_(path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw FormatError::inFile(path, "a regular file", S_ISDIR(st.st_mode) ? "a directory" : "a special file");
  file_ = std::fopen(path.c_str(), "rb");
  if (!file_) throw FormatError::inFile(path, "a readable file", std::strerror(errno));
  if (std::fseek(file_, 0, SEEK_END) != 0) {
    std::fclose(file_);
    throw FormatError::inFile(path, "a seekable regular file", std::strerror(errno));
  }
  long end = std::ftell(file_);
  std::fseek(file_, 0, SEEK_SET);
  if (end < 0) {
    std::fclose(file_);
    throw FormatError::inFile(path, "a seekable regular file", "no size");
  }
  size_ = static_cast<std::uint64_t>(end);
  buffer_.resize(kBufferBytes);
}

BinaryFileReader::~BinaryFileReader() {
  if (file_) std::fclose(file_);
}

bool BinaryFileReader::refill() {
  begin_ = 0;
  end_ = std::fread(buffer_.data(), 1, buffer_.size(), file_);
  return end_ > 0;
}

std::size_t BinaryFileReader::read(void* out, std::size_t n) {
  auto* dst = static_cast<unsigned char*>(out);
  std::size_t done = 0;
  while (done < n) {
    if (begin_ == end_) {
      // Large reads bypass the buffer.
      if (n - done >= buffer_.size()) {
        std::size_t got = std::fread(dst + done, 1, n - done, file_);
        done += got;
        offset_ += got;
        break;
      }
      if (!refill()) break;
    }
    std::size_t take = std::min(n - done, end_ - begin_);
    std::memcpy(dst + done, buffer_.data() + begin_, take);
    begin_ += take;
    done += take;
    offset_ += take;
  }
  return done;
}

void BinaryFileReader::seek(std::uint64_t offset) {
  std::fseek(file_, static_cast<long>(offset), SEEK_SET);
  begin_ = end_ = 0;
  offset_ = offset;
}

BinaryFileWriter::BinaryFileWriter(const std::string& path) : path_(path) {
  file_ = std::fopen(path.c_str(), "wb");
  if (!file_) throw FormatError::inFile(path, "a writable file", std::strerror(errno));
  buffer_.reserve(kBufferBytes);
}

BinaryFileWriter::~BinaryFileWriter() {
  if (!file_) return;
  if (!buffer_.empty()) std::fwrite(buffer_.data(), 1, buffer_.size(), file_);
  std::fclose(file_);
}

void BinaryFileWriter::fail(const char* what) {
  int e = errno;
  if (file_) std::fclose(file_);
  file_ = nullptr;
  buffer_.clear();
  throw FormatError::atOffset(path_, written_, std::string("to ") + what, std::strerror(e));
}

void BinaryFileWriter::write(const void* data, std::size_t n) {
  if (!file_) throw FormatError::inFile(path_, "an open file to write", "it is closed");
  const auto* p = static_cast<const unsigned char*>(data);
  if (buffer_.size() + n > kBufferBytes) flush();
  if (n >= kBufferBytes) {
    if (std::fwrite(p, 1, n, file_) != n) fail("write");
  } else {
    buffer_.insert(buffer_.end(), p, p + n);
  }
  written_ += n;
}

void BinaryFileWriter::flush() {
  if (!file_) return;
  if (!buffer_.empty()) {
    if (std::fwrite(buffer_.data(), 1, buffer_.size(), file_) != buffer_.size()) fail("write");
    buffer_.clear();
  }
  if (std::fflush(file_) != 0) fail("flush");
}

void BinaryFileWriter::sync() {
  flush();
  if (file_ && ::fsync(::fileno(file_)) != 0) fail("fsync");
}

void BinaryFileWriter::close() {
  if (!file_) return;
  flush();
  std::FILE* f = file_;
  file_ = nullptr;
  if (std::fclose(f) != 0) {
    int e = errno;
    throw FormatError::atOffset(path_, written_, "to close the file", std::strerror(e));
  }
}

void BinaryFileWriter::patch(std::uint64_t offset, const void* data, std::size_t n) {
  flush();
  long here = std::ftell(file_);
  if (std::fseek(file_, static_cast<long>(offset), SEEK_SET) != 0) fail("seek");
  if (std::fwrite(data, 1, n, file_) != n) fail("write");
  if (std::fseek(file_, here, SEEK_SET) != 0) fail("seek");
}

void byteSwap32(void* data, std::size_t count) {
  auto* p = static_cast<unsigned char*>(data);
  for (std::size_t i = 0; i < count; ++i, p += 4) {
    std::swap(p[0], p[3]);
    std::swap(p[1], p[2]);
  }
}

}  // namespace emalive::protocol::detail
