#include "cyclone_sertype.hpp"

#include <dds/ddsi/q_radmin.h>
#include <dds/ddsrt/md5.h>
#include <dds/ddsrt/mh3.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

namespace hrc::comm::detail::cyclonedds {
namespace {

const HrcSertype& st_of(const ddsi_sertype* t) { return *reinterpret_cast<const HrcSertype*>(t); }
HrcSerdata* sd_of(ddsi_serdata* d) { return reinterpret_cast<HrcSerdata*>(d); }
const HrcSerdata* sd_of(const ddsi_serdata* d) { return reinterpret_cast<const HrcSerdata*>(d); }

HrcSerdata* new_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind) {
  auto* d = new HrcSerdata();
  ddsi_serdata_init(&d->c, type, kind);
  return d;
}

// Key-only payload: CDR_BE encapsulation followed by the big-endian key, which for fixed-size keys of
// at most 16 bytes is exactly the key hash prefix (the interop rule of DDS-INTEROP §1.4).
void set_key_payload(HrcSerdata* d, std::size_t key_size) {
  d->size = static_cast<std::uint32_t>(4 + key_size);
  std::uint8_t* p = d->bytes.reset((d->size + 3u) & ~3u);
  std::fill_n(p, d->bytes.size(), std::uint8_t{0});
  std::copy_n(d->key.begin(), key_size, p + 4);
}

void finish(HrcSerdata* d, const ddsi_sertype* type) {
  const auto& ops = *st_of(type).ops;
  d->c.hash = ops.keyed ? ddsrt_mh3(d->key.data(), d->key.size(), type->serdata_basehash) : type->serdata_basehash;
}

// Key of a received data payload: decode the sample once (keyed topics only).
bool compute_key(HrcSerdata* d, const TypeOps& ops) {
  if (!ops.keyed) return true;
  void* tmp = ops.create();
  bool ok = true;
  try {
    ops.deserialize(tmp, d->bytes.data(), d->size);
    d->key = ops.key_hash(tmp);
  } catch (const std::exception&) {
    ok = false;
  }
  ops.destroy(tmp);
  return ok;
}

ddsi_serdata* from_bytes_done(HrcSerdata* d, const ddsi_sertype* type, ddsi_serdata_kind kind) {
  const auto& ops = *st_of(type).ops;
  if (kind == SDK_DATA) {
    if (!compute_key(d, ops)) {
      delete d;
      return nullptr;  // malformed: Cyclone drops the sample
    }
  } else if (ops.keyed && d->size >= 4 && d->bytes.data()[1] == 0x00) {
    // Key-only payload in big endian: the key bytes follow the header.
    const std::size_t n = std::min<std::size_t>(ops.max_key_size, d->size - 4);
    std::copy_n(d->bytes.data() + 4, n, d->key.begin());
  }
  finish(d, type);
  return &d->c;
}

ddsi_serdata* sd_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* frag, size_t size) {
  auto* d = new_serdata(type, kind);
  // Sized once without zero-filling, each byte copied once with memcpy; only the padding is cleared.
  std::uint8_t* p = d->bytes.reset((size + 3) & ~std::size_t{3});
  d->size = static_cast<std::uint32_t>(size);
  std::uint32_t off = 0;
  for (; frag && off < size; frag = frag->nextfrag) {  // fragments may overlap: copy only what is new
    const std::uint32_t end = std::min(frag->maxp1, static_cast<std::uint32_t>(size));
    if (end > off) {
      const unsigned char* payload = NN_RMSG_PAYLOADOFF(frag->rmsg, NN_RDATA_PAYLOAD_OFF(frag));
      std::memcpy(p + off, payload + (off - frag->min), end - off);
      off = end;
    }
  }
  std::fill(p + off, p + d->bytes.size(), std::uint8_t{0});  // padding (and, defensively, a short chain)
  return from_bytes_done(d, type, kind);
}

ddsi_serdata* sd_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                              const ddsrt_iovec_t* iov, size_t size) {
  auto* d = new_serdata(type, kind);
  std::uint8_t* p = d->bytes.reset((size + 3) & ~std::size_t{3});
  std::size_t off = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && off < size; ++i) {
    const std::size_t n = std::min(static_cast<std::size_t>(iov[i].iov_len), size - off);
    std::memcpy(p + off, iov[i].iov_base, n);
    off += n;
  }
  std::fill(p + off, p + d->bytes.size(), std::uint8_t{0});
  d->size = static_cast<std::uint32_t>(size);
  return from_bytes_done(d, type, kind);
}

ddsi_serdata* sd_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash* kh) {
  const auto& ops = *st_of(type).ops;
  if (ops.max_key_size > 16) return nullptr;
  auto* d = new_serdata(type, SDK_KEY);
  std::memcpy(d->key.data(), kh->value, 16);
  set_key_payload(d, ops.max_key_size);
  finish(d, type);
  return &d->c;
}

ddsi_serdata* sd_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  const auto& ops = *st_of(type).ops;
  auto* d = new_serdata(type, kind);
  try {
    if (ops.keyed) d->key = ops.key_hash(sample);
    if (kind == SDK_DATA) {
      // Sized once, written once: no zero-fill before the body, only the padding is cleared.
      const std::size_t n = ops.serialized_size(sample);
      std::uint8_t* p = d->bytes.reset((n + 3) & ~std::size_t{3});
      const std::size_t written = ops.serialize_into(sample, p, n);
      std::fill(p + written, p + d->bytes.size(), std::uint8_t{0});
      d->size = static_cast<std::uint32_t>(written);
    } else {
      set_key_payload(d, ops.max_key_size);
    }
  } catch (const std::exception&) {
    delete d;
    return nullptr;
  }
  finish(d, type);
  return &d->c;
}

void sd_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, sd_of(d)->bytes.data() + off, sz);
}

ddsi_serdata* sd_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = const_cast<std::uint8_t*>(sd_of(d)->bytes.data() + off);
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void sd_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool sd_to_sample(const ddsi_serdata* d, void* sample, void**, void*) {
  const auto* s = sd_of(d);
  if (s->c.kind != SDK_DATA) return true;  // key-only: key fields cannot be rebuilt; invalid samples are ignored
  try {
    st_of(s->c.type).ops->deserialize(sample, s->bytes.data(), s->size);
    return true;
  } catch (const std::exception&) {
    return false;
  }
}

ddsi_serdata* sd_to_untyped(const ddsi_serdata* d) {
  const auto* s = sd_of(d);
  auto* u = new_serdata(s->c.type, SDK_KEY);
  u->key = s->key;
  set_key_payload(u, st_of(s->c.type).ops->max_key_size);
  u->c.hash = s->c.hash;
  u->c.type = nullptr;  // untyped: shared across topics in Cyclone's key map
  return &u->c;
}

bool sd_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void*, void**, void*) { return true; }

bool sd_eqkey(const ddsi_serdata* a, const ddsi_serdata* b) { return sd_of(a)->key == sd_of(b)->key; }

uint32_t sd_get_size(const ddsi_serdata* d) { return sd_of(d)->size; }

void sd_free(ddsi_serdata* d) { delete sd_of(d); }

size_t sd_print(const ddsi_sertype* type, const ddsi_serdata* d, char* buf, size_t size) {
  const int n = std::snprintf(buf, size, "%s sample of %u bytes", type ? type->type_name : "untyped", sd_of(d)->size);
  return n < 0 ? 0 : static_cast<size_t>(n);
}

void sd_get_keyhash(const ddsi_serdata* d, ddsi_keyhash* buf, bool force_md5) {
  const auto* s = sd_of(d);
  const std::size_t n = s->c.type ? st_of(s->c.type).ops->max_key_size : 16;
  if (force_md5) {
    ddsrt_md5_state_t st;
    ddsrt_md5_init(&st);
    ddsrt_md5_append(&st, s->key.data(), static_cast<uint32_t>(n));
    ddsrt_md5_finish(&st, buf->value);
  } else {
    std::memcpy(buf->value, s->key.data(), 16);
  }
}

const ddsi_serdata_ops kSerdataOps = [] {
  ddsi_serdata_ops o{};
  o.eqkey = sd_eqkey;
  o.get_size = sd_get_size;
  o.from_ser = sd_from_ser;
  o.from_ser_iov = sd_from_ser_iov;
  o.from_keyhash = sd_from_keyhash;
  o.from_sample = sd_from_sample;
  o.to_ser = sd_to_ser;
  o.to_ser_ref = sd_to_ser_ref;
  o.to_ser_unref = sd_to_ser_unref;
  o.to_sample = sd_to_sample;
  o.to_untyped = sd_to_untyped;
  o.untyped_to_sample = sd_untyped_to_sample;
  o.free = sd_free;
  o.print = sd_print;
  o.get_keyhash = sd_get_keyhash;
  return o;
}();

void st_free(ddsi_sertype* t) {
  ddsi_sertype_fini(t);
  delete reinterpret_cast<HrcSertype*>(t);
}
void st_zero_samples(const ddsi_sertype*, void*, size_t) {}
void st_realloc_samples(void** ptrs, const ddsi_sertype* t, void*, size_t oldcount, size_t count) {
  // Only used by typed dds_read/take with loans, which hrc never calls; give each slot a fresh object.
  for (size_t i = oldcount; i < count; ++i) ptrs[i] = st_of(t).ops->create();
}
void st_free_samples(const ddsi_sertype* t, void** ptrs, size_t count, dds_free_op_t op) {
  if (op & DDS_FREE_ALL_BIT) {
    for (size_t i = 0; i < count; ++i) st_of(t).ops->destroy(ptrs[i]);
  }
}
bool st_equal(const ddsi_sertype* a, const ddsi_sertype* b) { return st_of(a).ops == st_of(b).ops; }
uint32_t st_hash(const ddsi_sertype* t) {
  const auto p = reinterpret_cast<std::uintptr_t>(st_of(t).ops);
  return static_cast<uint32_t>(p ^ (p >> 32));
}

const ddsi_sertype_ops kSertypeOps = [] {
  ddsi_sertype_ops o{};
  o.version = ddsi_sertype_v0;
  o.free = st_free;
  o.zero_samples = st_zero_samples;
  o.realloc_samples = st_realloc_samples;
  o.free_samples = st_free_samples;
  o.equal = st_equal;
  o.hash = st_hash;
  return o;
}();

}  // namespace

ddsi_sertype* make_sertype(const TypeOps& ops) {
  auto* st = new HrcSertype();
  st->ops = &ops;
  const std::string name(ops.type_name);
  ddsi_sertype_init_flags(&st->c, name.c_str(), &kSertypeOps, &kSerdataOps,
                          ops.keyed ? 0u : DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY);
  st->c.allowed_data_representation = DDS_DATA_REPRESENTATION_FLAG_XCDR1;
  return &st->c;
}

}  // namespace hrc::comm::detail::cyclonedds
