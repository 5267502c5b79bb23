#include "firmware/app/record_store.hpp"

#include "drivers/common/little_endian.hpp"

namespace tn::app {
namespace {
using drivers::GetLe32;
using drivers::PutLe32;
}  // namespace

bool RecordStore::Valid(std::size_t i, Header& h) const {
  drivers::NvStorage& s = *slots_[i];
  std::uint8_t raw[kHeaderSize];
  if (s.Size() < kHeaderSize || FromDriver(s.Read(0, raw, kHeaderSize)) != Status::kOk) return false;
  h = Header{GetLe32(raw), GetLe32(raw + 4), GetLe32(raw + 8), GetLe32(raw + 12)};
  if (h.magic != kMagic || h.length == 0 || h.length > s.Size() - kHeaderSize) return false;
  // CRC over sequence, length and payload, streamed in chunks (no buffer the size of the record).
  std::uint32_t crc = Crc32(raw + 4, 8);
  std::uint8_t chunk[64];
  for (std::size_t done = 0; done < h.length;) {
    const std::size_t n = h.length - done < sizeof(chunk) ? h.length - done : sizeof(chunk);
    if (FromDriver(s.Read(kHeaderSize + done, chunk, n)) != Status::kOk) return false;
    crc = Crc32(chunk, n, crc);
    done += n;
  }
  return crc == h.crc;
}

int RecordStore::Newest(Header& h) const {
  Header a{}, b{};
  const bool va = Valid(0, a);
  const bool vb = Valid(1, b);
  if (va && vb) {
    // Serial-number comparison so the sequence may wrap.
    const bool b_newer = static_cast<std::int32_t>(b.sequence - a.sequence) > 0;
    h = b_newer ? b : a;
    return b_newer ? 1 : 0;
  }
  if (va) {
    h = a;
    return 0;
  }
  if (vb) {
    h = b;
    return 1;
  }
  return -1;
}

std::uint32_t RecordStore::NewestSequence() const {
  Header h{};
  return Newest(h) < 0 ? 0u : h.sequence;
}

Status RecordStore::Load(std::uint8_t* out, std::size_t cap, std::size_t& len) const {
  if (out == nullptr) return Status::kInvalidArgument;
  Header h{};
  const int i = Newest(h);
  if (i < 0) return Status::kUnavailable;
  if (h.length > cap) return Status::kOutOfRange;
  const Status st = FromDriver(slots_[i]->Read(kHeaderSize, out, h.length));
  if (st != Status::kOk) return st;
  len = h.length;
  return Status::kOk;
}

Status RecordStore::Load(std::uint8_t* out, std::size_t cap, std::size_t& len, RecordAccept accept, void* ctx,
                         LoadReport* report) const {
  if (out == nullptr) return Status::kInvalidArgument;
  LoadReport rep;
  Header h[2]{};
  const bool valid[2] = {Valid(0, h[0]), Valid(1, h[1])};
  const bool b_first =
      valid[1] && (!valid[0] || static_cast<std::int32_t>(h[1].sequence - h[0].sequence) > 0);
  const int order[2] = {b_first ? 1 : 0, b_first ? 0 : 1};
  Status result = Status::kUnavailable;
  for (const int i : order) {
    if (!valid[i]) continue;
    bool ok = h[i].length <= cap;
    if (ok) {
      const Status st = FromDriver(slots_[i]->Read(kHeaderSize, out, h[i].length));
      if (st != Status::kOk) return st;
      ok = accept == nullptr || accept(out, h[i].length, ctx);
    }
    if (ok) {
      rep.slot = i;
      rep.sequence = h[i].sequence;
      len = h[i].length;
      result = Status::kOk;
      break;
    }
    if (rep.rejected_slot < 0) {
      rep.rejected_slot = i;
      rep.rejected_sequence = h[i].sequence;
    }
    result = Status::kDataLoss;
  }
  if (report != nullptr) *report = rep;
  return result;
}

void RecordStore::SaveTarget(int keep_slot, std::size_t& target, std::uint32_t& sequence) const {
  Header newest{};
  const int cur = Newest(newest);
  // Never the slot holding the newest good record (or the one the caller keeps).
  target = keep_slot >= 0 ? static_cast<std::size_t>(1 - keep_slot) : cur == 0 ? 1u : 0u;
  sequence = cur < 0 ? 1u : newest.sequence + 1u;  // above both valid records
}

void RecordStore::MakeHeader(std::uint32_t sequence, const std::uint8_t* data, std::size_t len,
                             std::uint8_t out[kHeaderSize]) {
  PutLe32(out, kMagic);
  PutLe32(out + 4, sequence);
  PutLe32(out + 8, static_cast<std::uint32_t>(len));
  PutLe32(out + 12, Crc32(data, len, Crc32(out + 4, 8)));
}

Status RecordStore::Save(const std::uint8_t* data, std::size_t len, int keep_slot) {
  if (data == nullptr || len == 0 || keep_slot < -1 || keep_slot > 1) return Status::kInvalidArgument;
  std::size_t target = 0;
  std::uint32_t seq = 0;
  SaveTarget(keep_slot, target, seq);
  drivers::NvStorage& s = *slots_[target];
  if (s.Size() < kHeaderSize || len > s.Size() - kHeaderSize) return Status::kOutOfRange;
  std::uint8_t raw[kHeaderSize];
  MakeHeader(seq, data, len, raw);
  Status st = FromDriver(s.Erase());
  if (st != Status::kOk) return st;
  // Payload first, header last: a power loss mid-way leaves a slot without a valid magic/CRC.
  st = FromDriver(s.Write(kHeaderSize, data, len));
  if (st != Status::kOk) return st;
  st = FromDriver(s.Write(0, raw, kHeaderSize));
  if (st != Status::kOk) return st;
  Header check{};
  if (!Valid(target, check) || check.sequence != seq) return Status::kDataLoss;
  return Status::kOk;
}

}  // namespace tn::app
