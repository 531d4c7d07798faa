#include "lib/mat5_layout.h"

#include <zlib.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "lib/errors.h"

namespace lvlin {
namespace fs = std::filesystem;
namespace {

// MAT5 element types and array classes (MATLAB "MAT-File Format", level 5).
enum : uint32_t { kMiInt32 = 5, kMiUInt32 = 6, kMiMatrix = 14, kMiCompressed = 15, kMiUtf8 = 16 };
enum : uint32_t { kCell = 1, kStruct = 2, kChar = 4, kSparse = 5, kFirstNumeric = 6, kLastNumeric = 15, kOpaque = 17 };
constexpr uint32_t kComplexFlag = 0x0800;
constexpr uint64_t kFileHeaderBytes = 128;
constexpr uint64_t kMinElementBytes = 8;  // a tag, for an empty element
constexpr uint64_t kHuge = std::numeric_limits<uint64_t>::max();

// Bytes per value of an element type; 0 for a type that holds no numbers.
uint64_t SizeOfType(uint32_t type) {
  static constexpr std::array<uint64_t, 19> sizes = {0, 1, 1, 2, 2, 4, 4, 4, 0, 8, 0, 0, 8, 8, 0, 0, 1, 2, 4};
  return type < sizes.size() ? sizes[type] : 0;
}

const char* ClassWord(uint32_t cls) {
  static constexpr std::array<const char*, 18> names = {
      "empty", "cell",   "struct", "object", "char",  "sparse", "double", "single",   "int8",
      "uint8", "int16",  "uint16", "int32",  "uint32", "int64", "uint64", "function", "opaque"};
  return cls < names.size() ? names[cls] : "unknown-class";
}

uint64_t SaturatingMul(uint64_t a, uint64_t b) {
  uint64_t r = 0;
  return __builtin_mul_overflow(a, b, &r) ? kHuge : r;
}

// ---- byte sources: the file, or the inflated stream of a compressed variable

class Source {
 public:
  virtual ~Source() = default;
  /// Reads exactly n bytes; false if the source ends first (or is corrupt).
  virtual bool Read(void* out, size_t n) = 0;
  bool Skip(uint64_t n) {
    std::array<char, 4096> scratch;
    for (; n > 0;) {
      const size_t step = n < scratch.size() ? static_cast<size_t>(n) : scratch.size();
      if (!Read(scratch.data(), step)) return false;
      n -= step;
    }
    return true;
  }
};

class FileSource : public Source {
 public:
  explicit FileSource(std::ifstream& in) : in_(in) {}
  bool Read(void* out, size_t n) override {
    in_.read(static_cast<char*>(out), static_cast<std::streamsize>(n));
    return static_cast<size_t>(in_.gcount()) == n;
  }

 private:
  std::ifstream& in_;
};

// Inflates the `compressed` bytes that follow in `in`.
class InflateSource : public Source {
 public:
  InflateSource(std::ifstream& in, uint64_t compressed) : in_(in), left_(compressed) {
    ok_ = inflateInit(&z_) == Z_OK;
  }
  ~InflateSource() override {
    if (ok_) inflateEnd(&z_);
  }
  InflateSource(const InflateSource&) = delete;
  InflateSource& operator=(const InflateSource&) = delete;

  bool Read(void* out, size_t n) override {
    z_.next_out = static_cast<Bytef*>(out);
    z_.avail_out = static_cast<uInt>(n);
    while (ok_ && z_.avail_out > 0) {
      if (z_.avail_in == 0 && !Refill()) return false;
      const int rc = inflate(&z_, Z_NO_FLUSH);
      if (rc == Z_STREAM_END) return z_.avail_out == 0;
      if (rc != Z_OK) return false;
    }
    return ok_;
  }

 private:
  bool Refill() {
    if (left_ == 0) return false;
    const size_t step = left_ < buffer_.size() ? static_cast<size_t>(left_) : buffer_.size();
    in_.read(reinterpret_cast<char*>(buffer_.data()), static_cast<std::streamsize>(step));
    if (static_cast<size_t>(in_.gcount()) != step) return false;
    left_ -= step;
    z_.next_in = buffer_.data();
    z_.avail_in = static_cast<uInt>(step);
    return true;
  }

  std::ifstream& in_;
  uint64_t left_;
  z_stream z_{};
  bool ok_ = false;
  std::array<Bytef, 16384> buffer_{};
};

// ---- the walk ----------------------------------------------------------------

struct Tag {
  uint32_t type = 0;
  uint64_t bytes = 0;
  bool small = false;  // data packed into the tag's second word
  std::array<unsigned char, 4> packed{};
};

class Walker {
 public:
  Walker(const fs::path& path, bool swap) : path_(path), swap_(swap) {}

  // One miMATRIX element of `bytes` bytes (its tag already read) from `src`.
  void Matrix(Source& src, uint64_t bytes, bool top) {
    uint64_t budget = bytes;
    if (budget == 0) return;  // an empty placeholder
    const auto [cls, complex] = ReadFlags(src, budget);
    // Opaque objects (string arrays, MCOS subsystem data) have no dimensions
    // sub-element; libmatio does not read them: stay within bounds only.
    if (cls == kOpaque) {
      Skip(src, budget, budget, "its data");
      return;
    }
    const std::vector<uint64_t> dims = ReadDims(src, budget);
    const std::string name = ReadName(src, budget);
    if (top) variable_ = name;
    uint64_t count = 1;
    for (uint64_t d : dims) count = SaturatingMul(count, d);
    if (cls == kCell) Elements(src, budget, count, dims, cls);
    if (cls == kStruct) Struct(src, budget, count, dims);
    if (cls == kSparse) SparseParts(src, budget, complex ? 4 : 3);
    if (cls == kChar || (cls >= kFirstNumeric && cls <= kLastNumeric)) {
      Values(src, budget, count, dims, cls);
      if (complex) Values(src, budget, count, dims, cls);
    }
    Skip(src, budget, budget, "its data");  // anything else: within bounds
  }

  [[noreturn]] void Damaged(const std::string& what) const {
    const std::string who = variable_.empty() ? "a variable" : "variable '" + variable_ + "'";
    throw InputError(InputLocation{path_.string(), std::nullopt, {}},
                     "damaged or truncated .mat file: " + who + " " + what);
  }

 private:
  uint32_t Word(const unsigned char* p) const {
    uint32_t w = 0;
    std::memcpy(&w, p, 4);
    return swap_ ? __builtin_bswap32(w) : w;
  }

  void Take(Source& src, void* out, size_t n, uint64_t& budget, const char* what) {
    if (n > budget) Damaged(std::string("ends inside ") + what);
    if (!src.Read(out, n)) Damaged(std::string("is cut short inside ") + what);
    budget -= n;
  }

  void Skip(Source& src, uint64_t n, uint64_t& budget, const char* what) {
    if (n > budget) Damaged(std::string("ends inside ") + what);
    if (!src.Skip(n)) Damaged(std::string("is cut short inside ") + what);
    budget -= n;
  }

  Tag ReadTag(Source& src, uint64_t& budget, const char* what) {
    std::array<unsigned char, 8> raw;
    Take(src, raw.data(), raw.size(), budget, what);
    Tag t;
    const uint32_t first = Word(raw.data());
    t.small = (first >> 16) != 0;
    t.type = t.small ? first & 0xffff : first;
    t.bytes = t.small ? first >> 16 : Word(raw.data() + 4);
    if (t.small && t.bytes > 4) Damaged(std::string("has a malformed tag for ") + what);
    std::memcpy(t.packed.data(), raw.data() + 4, 4);
    return t;
  }

  // The data of `t` into `out` (at most out.size() bytes kept), padding skipped.
  void TagData(Source& src, const Tag& t, std::vector<unsigned char>& out, uint64_t& budget, const char* what) {
    if (t.small) {
      out.assign(t.packed.begin(), t.packed.begin() + static_cast<long>(t.bytes));
      return;
    }
    if (t.bytes > budget) Damaged(std::string("ends inside ") + what);
    out.resize(static_cast<size_t>(t.bytes));
    Take(src, out.data(), out.size(), budget, what);
    SkipPadding(src, t.bytes, budget);
  }

  void SkipTagData(Source& src, const Tag& t, uint64_t& budget, const char* what) {
    if (t.small) return;
    Skip(src, t.bytes, budget, what);
    SkipPadding(src, t.bytes, budget);
  }

  // Sub-elements start on 8-byte boundaries; a missing last padding is tolerated.
  void SkipPadding(Source& src, uint64_t bytes, uint64_t& budget) {
    const uint64_t pad = (8 - bytes % 8) % 8;
    Skip(src, pad < budget ? pad : budget, budget, "padding");
  }

  std::pair<uint32_t, bool> ReadFlags(Source& src, uint64_t& budget) {
    const Tag t = ReadTag(src, budget, "its array flags");
    std::vector<unsigned char> data;
    TagData(src, t, data, budget, "its array flags");
    if (data.size() < 4) Damaged("has malformed array flags");
    const uint32_t flags = Word(data.data());
    return {flags & 0xff, (flags & kComplexFlag) != 0};
  }

  std::vector<uint64_t> ReadDims(Source& src, uint64_t& budget) {
    const Tag t = ReadTag(src, budget, "its dimensions");
    // libmatio takes dimensions only from a miINT32 element (and leaves a
    // variable without any, which its readers then index, otherwise).
    if (t.type != kMiInt32 || t.bytes % 4 != 0 || t.bytes > 4 * 32) Damaged("has malformed dimensions");
    std::vector<unsigned char> data;
    TagData(src, t, data, budget, "its dimensions");
    std::vector<uint64_t> dims;
    for (size_t k = 0; k + 4 <= data.size(); k += 4) {
      const auto d = static_cast<int32_t>(Word(data.data() + k));
      if (d < 0) Damaged("has a negative dimension");
      dims.push_back(static_cast<uint64_t>(d));
    }
    return dims;
  }

  std::string ReadName(Source& src, uint64_t& budget) {
    const Tag t = ReadTag(src, budget, "its name");
    if (t.bytes > 4096) Damaged("has a malformed name");
    std::vector<unsigned char> data;
    TagData(src, t, data, budget, "its name");
    return std::string(data.begin(), data.end());
  }

  std::string Shape(const std::vector<uint64_t>& dims, uint32_t cls) const {
    std::string s;
    for (uint64_t d : dims) s += (s.empty() ? "" : "x") + std::to_string(d);
    return s + " " + ClassWord(cls);
  }

  [[noreturn]] void Short(const std::vector<uint64_t>& dims, uint32_t cls, uint64_t needed, uint64_t held,
                          bool at_least) const {
    const std::string need = needed == kHuge ? "more than 18446744073709551615" : std::to_string(needed);
    throw InputError(InputLocation{path_.string(), std::nullopt, {}},
                     "variable '" + variable_ + "': " + Shape(dims, cls) + " needs " + (at_least ? "at least " : "") +
                         need + " bytes of data, the file holds " + std::to_string(held));
  }

  // The real (or imaginary) part of a numeric or char array.
  void Values(Source& src, uint64_t& budget, uint64_t count, const std::vector<uint64_t>& dims, uint32_t cls) {
    if (count == 0) {
      // An empty array may still carry a data element, and libmatio
      // allocates what its tag says: it must lie within the variable.
      if (budget >= 8) SkipTagData(src, ReadTag(src, budget, "its data"), budget, "its data");
      return;
    }
    const Tag t = ReadTag(src, budget, "its data");
    const uint64_t size = t.type == kMiUtf8 ? 1 : SizeOfType(t.type);
    if (size == 0) Damaged("has data of unknown type " + std::to_string(t.type));
    const uint64_t needed = SaturatingMul(count, size);
    const uint64_t held = t.small ? t.bytes : (t.bytes < budget ? t.bytes : budget);
    if (held < needed) Short(dims, cls, needed, held, false);
    SkipTagData(src, t, budget, "its data");
  }

  // Row indices, column pointers, real (and imaginary) values: each within bounds.
  void SparseParts(Source& src, uint64_t& budget, int parts) {
    for (int k = 0; k < parts && budget > 0; ++k) SkipTagData(src, ReadTag(src, budget, "its sparse data"), budget, "its sparse data");
  }

  // `count` child miMATRIX elements (cell elements, struct fields).
  void Elements(Source& src, uint64_t& budget, uint64_t count, const std::vector<uint64_t>& dims, uint32_t cls) {
    const uint64_t needed = SaturatingMul(count, kMinElementBytes);
    if (needed > budget) Short(dims, cls, needed, budget, true);
    for (uint64_t k = 0; k < count; ++k) {
      const Tag t = ReadTag(src, budget, "an element");
      if (t.small || t.type != kMiMatrix) Damaged("has an element that is not an array");
      if (t.bytes > budget) Damaged("ends inside an element");
      budget -= t.bytes;
      Matrix(src, t.bytes, false);
    }
  }

  void Struct(Source& src, uint64_t& budget, uint64_t count, const std::vector<uint64_t>& dims) {
    const Tag len_tag = ReadTag(src, budget, "its field names");
    std::vector<unsigned char> len_data;
    TagData(src, len_tag, len_data, budget, "its field names");
    if (len_data.size() < 4) Damaged("has malformed field names");
    const uint32_t name_len = Word(len_data.data());
    const Tag names = ReadTag(src, budget, "its field names");
    const uint64_t fields = name_len == 0 ? 0 : names.bytes / name_len;
    SkipTagData(src, names, budget, "its field names");
    Elements(src, budget, SaturatingMul(count, fields), dims, kStruct);
  }

  const fs::path& path_;
  bool swap_;
  std::string variable_;
};

// Byte order from the header's endian indicator; false if not a MAT5 header.
bool ReadHeader(std::ifstream& in, bool& swap) {
  std::array<unsigned char, kFileHeaderBytes> header{};
  in.read(reinterpret_cast<char*>(header.data()), header.size());
  if (in.gcount() != static_cast<std::streamsize>(header.size())) return false;
  if (header[126] == 'I' && header[127] == 'M') return swap = false, true;
  if (header[126] == 'M' && header[127] == 'I') return swap = true, true;
  return false;
}

// One top-level element at `pos`; returns the position of the next.
uint64_t CheckTopElement(std::ifstream& in, Walker& walker, uint64_t pos, uint64_t file_size, bool swap) {
  std::array<unsigned char, 8> raw;
  FileSource file(in);
  if (!file.Read(raw.data(), raw.size())) walker.Damaged("at byte " + std::to_string(pos) + " is cut short");
  uint32_t type = 0, bytes = 0;
  std::memcpy(&type, raw.data(), 4);
  std::memcpy(&bytes, raw.data() + 4, 4);
  if (swap) type = __builtin_bswap32(type), bytes = __builtin_bswap32(bytes);
  const uint64_t left = file_size - pos - raw.size();
  if (bytes > left)
    walker.Damaged("at byte " + std::to_string(pos) + " declares " + std::to_string(bytes) +
                   " bytes, the file holds " + std::to_string(left) + " more");
  if (type == kMiMatrix) walker.Matrix(file, bytes, true);
  if (type == kMiCompressed) {
    InflateSource inflated(in, bytes);
    std::array<unsigned char, 8> inner;
    if (!inflated.Read(inner.data(), inner.size())) walker.Damaged("at byte " + std::to_string(pos) + " is corrupt");
    uint32_t inner_type = 0, inner_bytes = 0;
    std::memcpy(&inner_type, inner.data(), 4);
    std::memcpy(&inner_bytes, inner.data() + 4, 4);
    if (swap) inner_type = __builtin_bswap32(inner_type), inner_bytes = __builtin_bswap32(inner_bytes);
    if (inner_type == kMiMatrix) walker.Matrix(inflated, inner_bytes, true);
  }
  return pos + raw.size() + bytes;
}

}  // namespace

void CheckMat5Layout(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  bool swap = false;
  if (!in || !ReadHeader(in, swap)) return;  // not MAT5: libmatio's own checks
  std::error_code ec;
  const uint64_t file_size = fs::file_size(path, ec);
  if (ec) return;
  for (uint64_t pos = kFileHeaderBytes; file_size - pos >= 8;) {
    Walker walker(path, swap);
    in.clear();
    in.seekg(static_cast<std::streamoff>(pos));
    pos = CheckTopElement(in, walker, pos, file_size, swap);
  }
}

}  // namespace lvlin
