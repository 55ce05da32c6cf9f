#include "iahrl/graph/mcap.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include <lz4frame.h>
#include <zstd.h>

#include "iahrl/graph/crc32.hpp"

namespace iahrl::graph::mcap {

namespace {

// Record opcodes and the magic (MCAP specification, "Records").
enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F
};
constexpr char kMagic[] = "\x89MCAP0\r\n";
constexpr std::size_t kMagicSize = 8;

// --- little-endian encoding -----------------------------------------------------------------

template <class T>
void put_int(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));  // x86-64 and aarch64 are little-endian
  out.append(b, sizeof(T));
}
void put_str(std::string& out, const std::string& s) {
  put_int<uint32_t>(out, static_cast<uint32_t>(s.size()));
  out += s;
}
void put_map(std::string& out, const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& [k, v] : m) {
    put_str(body, k);
    put_str(body, v);
  }
  put_str(out, body);
}
std::string record(Op op, const std::string& content) {
  std::string r(1, static_cast<char>(op));
  put_int<uint64_t>(r, content.size());
  return r + content;
}

std::string schema_record(const Schema& s) {
  std::string c;
  put_int<uint16_t>(c, s.id);
  put_str(c, s.name);
  put_str(c, s.encoding);
  put_str(c, s.data);
  return record(kSchema, c);
}
std::string channel_record(const Channel& ch) {
  std::string c;
  put_int<uint16_t>(c, ch.id);
  put_int<uint16_t>(c, ch.schema_id);
  put_str(c, ch.topic);
  put_str(c, ch.message_encoding);
  put_map(c, ch.metadata);
  return record(kChannel, c);
}

std::string compression_name(Compression c) {
  switch (c) {
    case Compression::kZstd:
      return "zstd";
    case Compression::kLz4:
      return "lz4";
    case Compression::kNone:
      return "";
  }
  return "";
}

std::string compress(Compression c, const std::string& in) {
  if (c == Compression::kNone) return in;
  std::string out;
  if (c == Compression::kZstd) {
    out.resize(ZSTD_compressBound(in.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), in.data(), in.size(), 1);
    if (ZSTD_isError(n)) throw McapError(std::string("zstd: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  LZ4F_preferences_t prefs{};
  out.resize(LZ4F_compressFrameBound(in.size(), &prefs));
  const std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
  if (LZ4F_isError(n)) throw McapError(std::string("lz4: ") + LZ4F_getErrorName(n));
  out.resize(n);
  return out;
}

// The most a chunk may claim to hold uncompressed: the claim is read from the file and sizes an
// allocation, so a corrupt one must not ask for exabytes (found by tests/fuzz).
constexpr std::size_t kMaxChunkBytes = std::size_t{1} << 30;

std::string decompress(const std::string& name, const uint8_t* in, std::size_t size,
                       std::size_t uncompressed) {
  if (name.empty()) return std::string(reinterpret_cast<const char*>(in), size);
  if (uncompressed > kMaxChunkBytes)
    throw McapError("a chunk claims " + std::to_string(uncompressed) +
                    " bytes uncompressed (more than 1 GiB)");
  if (name == "zstd") {
    const unsigned long long framed = ZSTD_getFrameContentSize(in, size);
    if (framed == ZSTD_CONTENTSIZE_ERROR ||
        (framed != ZSTD_CONTENTSIZE_UNKNOWN && framed != uncompressed))
      throw McapError("a zstd chunk does not decompress");
  }
  std::string out(uncompressed, '\0');
  if (name == "zstd") {
    const std::size_t n = ZSTD_decompress(out.data(), out.size(), in, size);
    if (ZSTD_isError(n) || n != uncompressed) throw McapError("a zstd chunk does not decompress");
    return out;
  }
  if (name == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION);
    std::size_t dst = out.size(), src = size;
    const std::size_t rc = LZ4F_decompress(ctx, out.data(), &dst, in, &src, nullptr);
    LZ4F_freeDecompressionContext(ctx);
    if (LZ4F_isError(rc) || dst != uncompressed)
      throw McapError("an lz4 chunk does not decompress");
    return out;
  }
  throw McapError("unsupported chunk compression '" + name + "'");
}

uint32_t crc(uint32_t seed, const void* data, std::size_t size) {
  return crc32_of({static_cast<const std::byte*>(data), size}, seed);
}

// --- decoding -------------------------------------------------------------------------------

class Cursor {
 public:
  Cursor(const uint8_t* p, std::size_t n) : p_(p), end_(p + n) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  std::string str() {
    const auto n = get<uint32_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(p_), n);
    p_ += n;
    return s;
  }
  std::map<std::string, std::string> map() {
    const auto n = get<uint32_t>();
    need(n);
    Cursor body(p_, n);
    p_ += n;
    std::map<std::string, std::string> m;
    while (!body.done()) {
      std::string k = body.str();
      m[k] = body.str();
    }
    return m;
  }
  const uint8_t* here() const { return p_; }
  std::size_t left() const { return static_cast<std::size_t>(end_ - p_); }
  bool done() const { return p_ >= end_; }
  void skip(std::size_t n) {
    need(n);
    p_ += n;
  }

 private:
  void need(std::size_t n) const {
    if (left() < n) throw McapError("a record ends early");
  }
  const uint8_t* p_;
  const uint8_t* end_;
};

Schema parse_schema(Cursor c) {
  Schema s;
  s.id = c.get<uint16_t>();
  s.name = c.str();
  s.encoding = c.str();
  s.data = c.str();
  return s;
}
Channel parse_channel(Cursor c) {
  Channel ch;
  ch.id = c.get<uint16_t>();
  ch.schema_id = c.get<uint16_t>();
  ch.topic = c.str();
  ch.message_encoding = c.str();
  ch.metadata = c.map();
  return ch;
}
Message parse_message(Cursor c) {
  Message m;
  m.channel_id = c.get<uint16_t>();
  m.sequence = c.get<uint32_t>();
  m.log_time = c.get<uint64_t>();
  m.publish_time = c.get<uint64_t>();
  m.data = c.here();
  m.size = c.left();
  return m;
}

std::string system_error(const std::string& path, const std::string& what) {
  return path + ": " + what + ": " + std::strerror(errno);
}

}  // namespace

Compression parse_compression(const std::string& name) {
  if (name == "zstd") return Compression::kZstd;
  if (name == "lz4") return Compression::kLz4;
  if (name == "none" || name.empty()) return Compression::kNone;
  throw McapError("compression must be zstd, lz4 or none, got '" + name + "'");
}

// --- Writer ---------------------------------------------------------------------------------

Writer::Writer(const std::string& path, Options options) : path_(path), options_(options) {
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd_ < 0) throw McapError(system_error(path, "cannot create"));
  try {
    put(std::string(kMagic, kMagicSize));
    std::string h;
    put_str(h, options_.profile);
    put_str(h, "iahrl");
    put(record(kHeader, h));
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    closed_ = true;
    throw;
  }
}

Writer::~Writer() {
  try {
    close();
  } catch (...) {
  }
}

void Writer::put(const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw McapError(system_error(path_, "write failed"));
    }
    done += static_cast<std::size_t>(n);
  }
  data_crc_ = crc(data_crc_, bytes.data(), bytes.size());
  offset_ += bytes.size();
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding,
                            const std::string& data) {
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  schemas_.push_back(s);
  put(schema_record(s));  // before any chunk that uses it, so a scan finds it
  return s.id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic,
                             const std::string& message_encoding,
                             const std::map<std::string, std::string>& metadata) {
  Channel ch{static_cast<uint16_t>(channels_.size() + 1), schema_id, topic, message_encoding,
             metadata};
  channels_.push_back(ch);
  flush_chunk();  // messages of earlier chunks never refer to it; later ones come after it
  put(channel_record(ch));
  return ch.id;
}

void Writer::add_metadata(const std::string& name,
                          const std::map<std::string, std::string>& entries) {
  flush_chunk();
  std::string c;
  put_str(c, name);
  put_map(c, entries);
  const uint64_t at = offset_;
  const std::string r = record(kMetadata, c);
  put(r);
  std::string idx;
  put_int<uint64_t>(idx, at);
  put_int<uint64_t>(idx, r.size());
  put_str(idx, name);
  metadata_indexes_.push_back(record(kMetadataIndex, idx));
}

void Writer::write(const Message& m) {
  if (closed_) throw McapError(path_ + ": write after close");
  if (chunk_.empty()) chunk_start_ = chunk_end_ = m.log_time;
  chunk_messages_[m.channel_id].push_back({m.log_time, chunk_.size()});
  std::string r(1, static_cast<char>(kMessage));
  put_int<uint64_t>(r, 2 + 4 + 8 + 8 + m.size);
  put_int<uint16_t>(r, m.channel_id);
  put_int<uint32_t>(r, m.sequence);
  put_int<uint64_t>(r, m.log_time);
  put_int<uint64_t>(r, m.publish_time);
  chunk_ += r;
  chunk_.append(reinterpret_cast<const char*>(m.data), m.size);
  chunk_start_ = std::min(chunk_start_, m.log_time);
  chunk_end_ = std::max(chunk_end_, m.log_time);
  stats_.add(m.channel_id, m.log_time);
  if (chunk_.size() >= options_.chunk_size) flush_chunk();
}

void Writer::flush_chunk() {
  if (chunk_.empty()) return;
  const std::string body = compress(options_.compression, chunk_);
  std::string c;
  put_int<uint64_t>(c, chunk_start_);
  put_int<uint64_t>(c, chunk_end_);
  put_int<uint64_t>(c, chunk_.size());
  put_int<uint32_t>(c, crc(0, chunk_.data(), chunk_.size()));
  put_str(c, compression_name(options_.compression));
  put_int<uint64_t>(c, body.size());
  c += body;
  const uint64_t chunk_offset = offset_;
  const std::string chunk_record = record(kChunk, c);

  // Message indexes follow their chunk.
  std::string indexes;
  std::map<uint16_t, uint64_t> index_offsets;
  for (const auto& [channel, entries] : chunk_messages_) {
    index_offsets[channel] = chunk_offset + chunk_record.size() + indexes.size();
    std::string mi;
    put_int<uint16_t>(mi, channel);
    put_int<uint32_t>(mi, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [time, off] : entries) {
      put_int<uint64_t>(mi, time);
      put_int<uint64_t>(mi, off);
    }
    indexes += record(kMessageIndex, mi);
  }
  const std::size_t uncompressed = chunk_.size();
  chunk_.clear();
  chunk_messages_.clear();
  put(chunk_record + indexes);
  ++stats_.chunk_count;

  std::string ci;
  put_int<uint64_t>(ci, chunk_start_);
  put_int<uint64_t>(ci, chunk_end_);
  put_int<uint64_t>(ci, chunk_offset);
  put_int<uint64_t>(ci, chunk_record.size());
  std::string offsets;
  for (const auto& [channel, off] : index_offsets) {
    put_int<uint16_t>(offsets, channel);
    put_int<uint64_t>(offsets, off);
  }
  put_str(ci, offsets);
  put_int<uint64_t>(ci, indexes.size());
  put_str(ci, compression_name(options_.compression));
  put_int<uint64_t>(ci, body.size());
  put_int<uint64_t>(ci, uncompressed);
  chunk_indexes_.push_back(record(kChunkIndex, ci));
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  try {
    flush_chunk();
    std::string de;
    put_int<uint32_t>(de, data_crc_);
    put(record(kDataEnd, de));

    // Summary: groups of schemas, channels, statistics, chunk indexes, metadata indexes.
    const uint64_t summary_start = offset_;
    std::string summary, offsets;
    auto group = [&](Op op, const std::string& records) {
      if (records.empty()) return;
      std::string so;
      put_int<uint8_t>(so, op);
      put_int<uint64_t>(so, summary_start + summary.size());
      put_int<uint64_t>(so, records.size());
      offsets += record(kSummaryOffset, so);
      summary += records;
    };
    std::string s, ch, ci, mi;
    for (const auto& x : schemas_) s += schema_record(x);
    for (const auto& x : channels_) ch += channel_record(x);
    for (const auto& x : chunk_indexes_) ci += x;
    for (const auto& x : metadata_indexes_) mi += x;
    std::string st;
    put_int<uint64_t>(st, stats_.message_count);
    put_int<uint16_t>(st, static_cast<uint16_t>(schemas_.size()));
    put_int<uint32_t>(st, static_cast<uint32_t>(channels_.size()));
    put_int<uint32_t>(st, 0);  // attachments
    put_int<uint32_t>(st, static_cast<uint32_t>(metadata_indexes_.size()));
    put_int<uint32_t>(st, stats_.chunk_count);
    put_int<uint64_t>(st, stats_.message_start_time);
    put_int<uint64_t>(st, stats_.message_end_time);
    std::string counts;
    for (const auto& [id, n] : stats_.channel_message_counts) {
      put_int<uint16_t>(counts, id);
      put_int<uint64_t>(counts, n);
    }
    put_str(st, counts);
    group(kSchema, s);
    group(kChannel, ch);
    group(kStatistics, record(kStatistics, st));
    group(kChunkIndex, ci);
    group(kMetadataIndex, mi);
    const uint64_t offsets_start = summary_start + summary.size();

    // Footer: the summary CRC covers the summary, its offsets and the footer up to the CRC.
    std::string footer(1, static_cast<char>(kFooter));
    put_int<uint64_t>(footer, 8 + 8 + 4);
    put_int<uint64_t>(footer, summary.empty() ? 0 : summary_start);
    put_int<uint64_t>(footer, offsets.empty() ? 0 : offsets_start);
    std::string covered = summary + offsets + footer;
    put_int<uint32_t>(footer, crc(0, covered.data(), covered.size()));
    put(summary + offsets + footer + std::string(kMagic, kMagicSize));
  } catch (...) {
    ::close(fd_);
    fd_ = -1;
    throw;
  }
  if (::fsync(fd_) != 0 && errno != EINVAL) {
    const std::string why = system_error(path_, "fsync failed");
    ::close(fd_);
    throw McapError(why);
  }
  if (::close(fd_) != 0) throw McapError(system_error(path_, "close failed"));
  fd_ = -1;
}

// --- Reader ---------------------------------------------------------------------------------

struct Reader::Impl {
  std::string path;
  std::string bytes;  // the whole file (recordings are read by tools, not on hot paths)

  // Calls visit(op, content) for each complete record of the data section, decompressing
  // chunks; returns false when the data ends inside a record.
  bool scan(const std::function<void(uint8_t, Cursor)>& visit) {
    Cursor file(reinterpret_cast<const uint8_t*>(bytes.data()) + kMagicSize,
                bytes.size() - kMagicSize);
    while (!file.done()) {
      if (file.left() < 9) return false;
      const auto op = file.get<uint8_t>();
      const auto len = file.get<uint64_t>();
      if (len > file.left()) return false;
      Cursor content(file.here(), static_cast<std::size_t>(len));
      file.skip(static_cast<std::size_t>(len));
      if (op == kFooter || op == kDataEnd) return true;
      if (op == kChunk) {
        Cursor c = content;
        c.get<uint64_t>();
        c.get<uint64_t>();
        const auto uncompressed = c.get<uint64_t>();
        const auto expected_crc = c.get<uint32_t>();
        const std::string compression = c.str();
        const auto size = c.get<uint64_t>();
        if (size > c.left()) throw McapError(path + ": a chunk is larger than its record");
        const std::string records = decompress(compression, c.here(), size, uncompressed);
        if (expected_crc != 0 && crc(0, records.data(), records.size()) != expected_crc) {
          throw McapError(path + ": a chunk fails its CRC check");
        }
        Cursor inner(reinterpret_cast<const uint8_t*>(records.data()), records.size());
        while (!inner.done()) {
          const auto iop = inner.get<uint8_t>();
          const auto ilen = inner.get<uint64_t>();
          Cursor ic(inner.here(), static_cast<std::size_t>(ilen));
          inner.skip(static_cast<std::size_t>(ilen));
          visit(iop, ic);
        }
        continue;
      }
      visit(op, content);
    }
    return false;
  }

  // The summary section, if the footer and its CRC are intact.
  bool read_summary(Summary& out) {
    constexpr std::size_t kFooterSize = 1 + 8 + 8 + 8 + 4;
    if (bytes.size() < kMagicSize * 2 + kFooterSize) return false;
    if (bytes.compare(bytes.size() - kMagicSize, kMagicSize, kMagic, kMagicSize) != 0) return false;
    const std::size_t footer_at = bytes.size() - kMagicSize - kFooterSize;
    Cursor f(reinterpret_cast<const uint8_t*>(bytes.data()) + footer_at, kFooterSize);
    if (f.get<uint8_t>() != kFooter || f.get<uint64_t>() != 20) return false;
    const auto summary_start = f.get<uint64_t>();
    f.get<uint64_t>();
    const auto summary_crc = f.get<uint32_t>();
    if (summary_start == 0 || summary_start > footer_at) return false;
    if (summary_crc != 0 && crc(0, bytes.data() + summary_start,
                                footer_at + kFooterSize - 4 - summary_start) != summary_crc) {
      throw McapError(path + ": the summary fails its CRC check");
    }
    Cursor s(reinterpret_cast<const uint8_t*>(bytes.data()) + summary_start,
             footer_at - summary_start);
    while (!s.done()) {
      const auto op = s.get<uint8_t>();
      const auto len = s.get<uint64_t>();
      Cursor c(s.here(), static_cast<std::size_t>(len));
      s.skip(static_cast<std::size_t>(len));
      if (op == kSchema) out.schemas.push_back(parse_schema(c));
      if (op == kChannel) out.channels.push_back(parse_channel(c));
      if (op == kMetadataIndex) {
        const auto at = c.get<uint64_t>();
        const auto rlen = c.get<uint64_t>();
        if (at + rlen > bytes.size()) throw McapError(path + ": a metadata index points outside");
        Cursor m(reinterpret_cast<const uint8_t*>(bytes.data()) + at + 9,
                 static_cast<std::size_t>(rlen) - 9);
        std::string name = m.str();
        out.metadata[name] = m.map();
      }
      if (op == kStatistics) {
        Statistics& st = out.statistics;
        st.message_count = c.get<uint64_t>();
        c.get<uint16_t>();
        c.get<uint32_t>();
        c.get<uint32_t>();
        c.get<uint32_t>();
        st.chunk_count = c.get<uint32_t>();
        st.message_start_time = c.get<uint64_t>();
        st.message_end_time = c.get<uint64_t>();
        const auto n = c.get<uint32_t>();
        Cursor counts(c.here(), n);
        while (!counts.done()) {
          const auto id = counts.get<uint16_t>();
          st.channel_message_counts[id] = counts.get<uint64_t>();
        }
      }
    }
    out.has_summary = true;
    return true;
  }
};

Reader::Reader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) {
    throw McapError(path + ": no such file");
  }
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw McapError(system_error(path, "cannot open"));
  char buf[1 << 16];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof(buf))) > 0)
    impl_->bytes.append(buf, static_cast<std::size_t>(n));
  ::close(fd);
  const std::string& b = impl_->bytes;
  if (b.size() < kMagicSize || b.compare(0, kMagicSize, kMagic, kMagicSize) != 0) {
    throw McapError(path + ": not an MCAP file (bad magic)");
  }
  Cursor c(reinterpret_cast<const uint8_t*>(b.data()) + kMagicSize, b.size() - kMagicSize);
  try {
    if (c.get<uint8_t>() != kHeader) throw McapError("");
    const auto len = c.get<uint64_t>();
    Cursor h(c.here(), static_cast<std::size_t>(std::min<uint64_t>(len, c.left())));
    profile_ = h.str();
  } catch (const McapError&) {
    throw McapError(path + ": not an MCAP file (no header record after the magic)");
  }
}

Reader::~Reader() = default;

Summary Reader::summary() {
  Summary out;
  if (impl_->read_summary(out)) return out;
  // No intact summary: rebuild it from the data section.
  out = Summary{};
  out.truncated = !impl_->scan([&](uint8_t op, Cursor c) {
    if (op == kSchema) out.schemas.push_back(parse_schema(c));
    if (op == kChannel) out.channels.push_back(parse_channel(c));
    if (op == kMetadata) {
      std::string name = c.str();
      out.metadata[name] = c.map();
    }
    if (op == kMessage) {
      const Message m = parse_message(c);
      out.statistics.add(m.channel_id, m.log_time);
    }
    if (op == kChunk) ++out.statistics.chunk_count;
  });
  return out;
}

void Reader::for_each_message(const std::function<void(const Channel&, const Message&)>& visit) {
  std::map<uint16_t, Channel> channels;
  impl_->scan([&](uint8_t op, Cursor c) {
    if (op == kChannel) {
      Channel ch = parse_channel(c);
      channels[ch.id] = ch;
    }
    if (op == kMessage) {
      const Message m = parse_message(c);
      auto it = channels.find(m.channel_id);
      if (it == channels.end()) {
        throw McapError(impl_->path + ": a message refers to unknown channel " +
                        std::to_string(m.channel_id));
      }
      visit(it->second, m);
    }
  });
}

uint64_t reindex(const std::string& path, Compression compression) {
  Reader in(path);
  const Summary s = in.summary();
  const std::string tmp = path + ".reindex";
  uint64_t kept = 0;
  {
    Writer out(tmp, {in.profile(), compression, 1 << 20});
    std::map<uint16_t, uint16_t> schema_ids, channel_ids;
    for (const Schema& sc : s.schemas)
      schema_ids[sc.id] = out.add_schema(sc.name, sc.encoding, sc.data);
    for (const Channel& ch : s.channels) {
      channel_ids[ch.id] =
          out.add_channel(schema_ids[ch.schema_id], ch.topic, ch.message_encoding, ch.metadata);
    }
    for (const auto& [name, entries] : s.metadata) out.add_metadata(name, entries);
    in.for_each_message([&](const Channel& ch, const Message& m) {
      Message copy = m;
      copy.channel_id = channel_ids.at(ch.id);
      out.write(copy);
      ++kept;
    });
    out.close();
  }
  std::filesystem::rename(tmp, path);
  return kept;
}

}  // namespace iahrl::graph::mcap
