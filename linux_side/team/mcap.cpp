// MCAP writer and reader; see mcap.hpp (why our own). Layout written:
//   magic, Header, {Schema | Channel | Message}*, DataEnd, Footer, magic
// Every record: opcode (1 byte), length (uint64 LE), body. Strings: uint32 length + bytes.
#include "linux_side/team/mcap.hpp"

#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <utility>

namespace reflex::team::mcap {
namespace {
constexpr std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
enum Op : std::uint8_t { kHeader = 0x01, kFooter = 0x02, kSchema = 0x03, kChannel = 0x04, kMessage = 0x05, kChunk = 0x06, kDataEnd = 0x0F };

void put_le(std::vector<std::uint8_t>& b, std::uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
}
void put_str(std::vector<std::uint8_t>& b, const std::string& s) {
  put_le(b, s.size(), 4);
  b.insert(b.end(), s.begin(), s.end());
}

// Bounds-checked cursor over a byte range; any overrun sets `bad`.
struct Cursor {
  const std::uint8_t* p;
  std::size_t n, i = 0;
  bool bad = false;
  std::uint64_t le(int bytes) {
    if (n - i < static_cast<std::size_t>(bytes)) {
      bad = true;
      i = n;
      return 0;
    }
    std::uint64_t v = 0;
    for (int k = 0; k < bytes; ++k) v |= static_cast<std::uint64_t>(p[i + static_cast<std::size_t>(k)]) << (8 * k);
    i += static_cast<std::size_t>(bytes);
    return v;
  }
  std::string str() {
    const std::uint64_t len = le(4);
    if (bad || len > n - i) {
      bad = true;
      return {};
    }
    std::string s(reinterpret_cast<const char*>(p + i), len);
    i += len;
    return s;
  }
};
}  // namespace

Result<Writer> Writer::create(const std::string& path, const std::string& library) {
  Writer w;
  w.path_ = path;
  w.f_ = std::fopen(path.c_str(), "wb");
  if (!w.f_) return fail(Errc::io, path + ": cannot create: " + std::strerror(errno));
  if (std::fwrite(kMagic, 1, sizeof kMagic, w.f_) != sizeof kMagic) return fail(Errc::io, path + ": write failed");
  std::vector<std::uint8_t> b;
  put_str(b, "");  // profile: none (not a ROS 1/2 bag)
  put_str(b, library);
  if (auto r = w.record(kHeader, b); !r) return Unexpected<Error>{r.error()};
  return w;
}

Writer::Writer(Writer&& o) noexcept
    : f_(std::exchange(o.f_, nullptr)), path_(std::move(o.path_)), next_schema_(o.next_schema_), next_channel_(o.next_channel_),
      seq_(o.seq_), messages_(o.messages_) {}

Writer& Writer::operator=(Writer&& o) noexcept {
  if (this != &o) {
    (void)close();
    f_ = std::exchange(o.f_, nullptr);
    path_ = std::move(o.path_);
    next_schema_ = o.next_schema_;
    next_channel_ = o.next_channel_;
    seq_ = o.seq_;
    messages_ = o.messages_;
  }
  return *this;
}

Writer::~Writer() { (void)close(); }

Result<void> Writer::record(std::uint8_t op, const std::vector<std::uint8_t>& body) {
  if (!f_) return fail(Errc::io, path_ + ": closed");
  std::uint8_t head[9];
  head[0] = op;
  for (int i = 0; i < 8; ++i) head[1 + i] = static_cast<std::uint8_t>(static_cast<std::uint64_t>(body.size()) >> (8 * i));
  if (std::fwrite(head, 1, sizeof head, f_) != sizeof head || std::fwrite(body.data(), 1, body.size(), f_) != body.size())
    return fail(Errc::io, path_ + ": write failed: " + std::strerror(errno));
  return {};
}

Result<std::uint16_t> Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  std::vector<std::uint8_t> b;
  const std::uint16_t id = next_schema_++;
  put_le(b, id, 2);
  put_str(b, name);
  put_str(b, encoding);
  put_le(b, data.size(), 4);
  b.insert(b.end(), data.begin(), data.end());
  if (auto r = record(kSchema, b); !r) return Unexpected<Error>{r.error()};
  return id;
}

Result<std::uint16_t> Writer::add_channel(std::uint16_t schema, const std::string& topic, const std::string& message_encoding,
                                          const std::map<std::string, std::string>& metadata) {
  std::vector<std::uint8_t> b, meta;
  const std::uint16_t id = next_channel_++;
  put_le(b, id, 2);
  put_le(b, schema, 2);
  put_str(b, topic);
  put_str(b, message_encoding);
  for (const auto& [k, v] : metadata) {
    put_str(meta, k);
    put_str(meta, v);
  }
  put_le(b, meta.size(), 4);
  b.insert(b.end(), meta.begin(), meta.end());
  if (auto r = record(kChannel, b); !r) return Unexpected<Error>{r.error()};
  return id;
}

Result<void> Writer::write(std::uint16_t channel, std::uint64_t log_time, std::uint64_t publish_time, std::span<const std::uint8_t> data) {
  std::vector<std::uint8_t> b;
  b.reserve(22 + data.size());
  put_le(b, channel, 2);
  put_le(b, seq_++, 4);
  put_le(b, log_time, 8);
  put_le(b, publish_time, 8);
  b.insert(b.end(), data.begin(), data.end());
  if (auto r = record(kMessage, b); !r) return r;
  ++messages_;
  // A recording survives a crash of the monitor up to the last message.
  if (std::fflush(f_) != 0) return fail(Errc::io, path_ + ": flush failed: " + std::strerror(errno));
  return {};
}

Result<void> Writer::close() {
  if (!f_) return {};
  std::vector<std::uint8_t> end;
  put_le(end, 0, 4);  // data section CRC: not computed (0 = absent, per the spec)
  auto r = record(kDataEnd, end);
  std::vector<std::uint8_t> foot;
  put_le(foot, 0, 8);  // summary start: no summary section
  put_le(foot, 0, 8);  // summary offset start
  put_le(foot, 0, 4);  // summary CRC
  if (r) r = record(kFooter, foot);
  if (r && std::fwrite(kMagic, 1, sizeof kMagic, f_) != sizeof kMagic) r = fail(Errc::io, path_ + ": write failed");
  if (std::fclose(f_) != 0 && r) r = fail(Errc::io, path_ + ": close failed: " + std::strerror(errno));
  f_ = nullptr;
  return r;
}

Result<Reader> Reader::open(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return fail(Errc::not_found, path + ": cannot read");
  Reader r;
  r.bytes_.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  const auto& b = r.bytes_;
  if (b.size() < 2 * sizeof kMagic || std::memcmp(b.data(), kMagic, sizeof kMagic) != 0)
    return fail(Errc::parse, path + ": not an MCAP file (bad magic)");
  std::size_t i = sizeof kMagic;
  bool footer = false;
  while (i < b.size() && !footer) {
    if (b.size() - i < 9) return fail(Errc::parse, path + ": truncated record header at byte " + std::to_string(i));
    const std::uint8_t op = b[i];
    Cursor len{b.data() + i + 1, 8};
    const std::uint64_t n = len.le(8);
    const std::size_t body = i + 9;
    if (n > b.size() - body) return fail(Errc::parse, path + ": record at byte " + std::to_string(i) + " overruns the file");
    Cursor c{b.data() + body, static_cast<std::size_t>(n)};
    if (op == kSchema) {
      Schema s;
      s.id = static_cast<std::uint16_t>(c.le(2));
      s.name = c.str();
      s.encoding = c.str();
      s.data = c.str();
      if (!c.bad) r.schemas_[s.id] = std::move(s);
    } else if (op == kChannel) {
      Channel ch;
      ch.id = static_cast<std::uint16_t>(c.le(2));
      ch.schema_id = static_cast<std::uint16_t>(c.le(2));
      ch.topic = c.str();
      ch.message_encoding = c.str();
      const std::uint64_t mlen = c.le(4);
      const std::size_t mend = c.i + static_cast<std::size_t>(mlen);
      if (mlen > c.n - c.i) c.bad = true;
      while (!c.bad && c.i < mend) {
        std::string k = c.str();
        ch.metadata[k] = c.str();
      }
      if (!c.bad) r.channels_[ch.id] = std::move(ch);
    } else if (op == kMessage) {
      Message m;
      m.channel_id = static_cast<std::uint16_t>(c.le(2));
      m.sequence = static_cast<std::uint32_t>(c.le(4));
      m.log_time = c.le(8);
      m.publish_time = c.le(8);
      m.offset = body + c.i;
      m.size = static_cast<std::size_t>(n) - c.i;
      if (!c.bad) r.messages_.push_back(m);
    } else if (op == kChunk) {
      return fail(Errc::invalid_argument, path + ": chunked MCAP (byte " + std::to_string(i) +
                                              "): this reader handles unchunked files (as reflex-monitor --record writes them)");
    } else if (op == kFooter) {
      footer = true;
    }
    if (c.bad) return fail(Errc::parse, path + ": malformed record (opcode " + std::to_string(op) + ") at byte " + std::to_string(i));
    i = body + static_cast<std::size_t>(n);
  }
  // A file whose writer died has no footer: everything up to the last whole record is kept.
  for (const auto& m : r.messages_)
    if (!r.channels_.count(m.channel_id))
      return fail(Errc::parse, path + ": message on unknown channel " + std::to_string(m.channel_id));
  return r;
}

}  // namespace reflex::team::mcap
