#pragma once
// Buffered whole-block file access shared by the binary readers and writers: reads and writes go
// through a 256 KiB buffer, so frame-by-frame streaming costs one memcpy per frame, not one
// system call. Errors are FormatErrors naming the file.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

namespace emalive::protocol::detail {

class BinaryFileReader {
 public:
  explicit BinaryFileReader(const std::string& path);  // throws FormatError if it cannot open
  ~BinaryFileReader();
  BinaryFileReader(const BinaryFileReader&) = delete;
  BinaryFileReader& operator=(const BinaryFileReader&) = delete;

  // Copies up to n bytes; returns how many (fewer only at end of file).
  std::size_t read(void* out, std::size_t n);
  void seek(std::uint64_t offset);
  std::uint64_t offset() const { return offset_; }  // of the next byte read
  std::uint64_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  bool refill();
  std::string path_;
  std::FILE* file_ = nullptr;
  std::uint64_t size_ = 0;
  std::uint64_t offset_ = 0;
  std::vector<unsigned char> buffer_;
  std::size_t begin_ = 0, end_ = 0;
};

class BinaryFileWriter {
 public:
  explicit BinaryFileWriter(const std::string& path);  // truncates; throws FormatError
  ~BinaryFileWriter();  // closes, ignoring errors (call close() to see them)
  BinaryFileWriter(const BinaryFileWriter&) = delete;
  BinaryFileWriter& operator=(const BinaryFileWriter&) = delete;

  void write(const void* data, std::size_t n);
  void flush();  // to the OS
  void sync();   // flush + fsync
  void close();
  // Overwrites bytes already written (used to patch counts in headers); flushes first.
  void patch(std::uint64_t offset, const void* data, std::size_t n);
  bool isOpen() const { return file_ != nullptr; }
  const std::string& path() const { return path_; }

 private:
  void fail(const char* what);
  std::string path_;
  std::FILE* file_ = nullptr;
  std::vector<unsigned char> buffer_;
  std::uint64_t written_ = 0;
};

// Float32 byte order helpers. Host order is detected at compile time.
constexpr bool kHostLittleEndian = __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__;
void byteSwap32(void* data, std::size_t count);  // count 4-byte words in place
// Converts count floats between little-endian file order and host order (no-op on LE hosts).
inline void fromLittleEndian(float* v, std::size_t count) {
  if (!kHostLittleEndian) byteSwap32(v, count);
}

}  // namespace emalive::protocol::detail
