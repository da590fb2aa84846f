// SHA-256 (FIPS 180-4) for the provenance record of input files.
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <string>

namespace lab {

class Sha256 {
 public:
  Sha256();
  void update(const void* data, size_t size);
  void update(const std::string& s) { update(s.data(), s.size()); }
  std::array<uint8_t, 32> digest();  // finishes; the object must not be updated afterwards
  std::string hex();                 // digest() as 64 lowercase hex digits

 private:
  void block(const uint8_t* p);
  std::array<uint32_t, 8> h_;
  std::array<uint8_t, 64> buf_{};
  size_t buf_len_ = 0;
  uint64_t total_ = 0;  // bytes
};

std::string sha256_hex(const std::string& data);
// Hex digest of a file's bytes; lab::InputError "<path>: cannot read: ..." on failure.
std::string sha256_file(const std::string& path);

}  // namespace lab
