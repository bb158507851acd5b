#include "models/formats/checkpoint.hpp"

#include <zip.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <functional>
#include <iterator>
#include <memory>

namespace vkm::formats {
namespace {

using Kind = PickleValue::Kind;

[[noreturn]] void fail(const std::string& where, const std::string& what) { throw FormatError(where + ": " + what); }

struct StorageType {
  std::string dtype;
  std::size_t bytes;
};

StorageType storage_type(const std::string& global, const std::string& where) {
  static const std::map<std::string, StorageType> types = {
      {"torch.FloatStorage", {"float32", 4}}, {"torch.DoubleStorage", {"float64", 8}},
      {"torch.HalfStorage", {"float16", 2}},  {"torch.LongStorage", {"int64", 8}},
      {"torch.IntStorage", {"int32", 4}},     {"torch.ShortStorage", {"int16", 2}},
      {"torch.CharStorage", {"int8", 1}},     {"torch.ByteStorage", {"uint8", 1}},
      {"torch.BoolStorage", {"bool", 1}}};
  auto it = types.find(global);
  if (it == types.end()) fail(where, "unknown storage type " + global);
  return it->second;
}

float half_to_float(uint16_t h) {
  uint32_t sign = uint32_t(h >> 15) << 31, exp = (h >> 10) & 31, mant = h & 1023;
  if (exp == 0) return (sign ? -1.f : 1.f) * std::ldexp(float(mant), -24);
  if (exp == 31) return mant ? NAN : (sign ? -INFINITY : INFINITY);
  uint32_t bits = sign | ((exp + 112) << 23) | (mant << 13);
  float f;
  std::memcpy(&f, &bits, 4);
  return f;
}

float element(const std::string& dtype, const char* p) {
  auto get = [p](auto v) {
    std::memcpy(&v, p, sizeof v);
    return float(v);
  };
  if (dtype == "float32") return get(float());
  if (dtype == "float64") return get(double());
  if (dtype == "int64") return get(int64_t());
  if (dtype == "int32") return get(int32_t());
  if (dtype == "int16") return get(int16_t());
  if (dtype == "int8") return get(int8_t());
  if (dtype == "uint8" || dtype == "bool") return get(uint8_t());
  uint16_t h;
  std::memcpy(&h, p, 2);
  return half_to_float(h);
}

int64_t as_int(const PickleRef& v, const std::string& where, const char* what) {
  if (!v || !v->is(Kind::integer)) fail(where, std::string("expected an integer for ") + what);
  return v->integer;
}

std::vector<int64_t> int_tuple(const PickleRef& v, const std::string& where, const char* what) {
  if (!v || !v->is(Kind::tuple)) fail(where, std::string("expected a tuple for ") + what);
  std::vector<int64_t> out;
  for (const auto& item : v->items) out.push_back(as_int(item, where, what));
  return out;
}

// Where the raw bytes of each storage come from.
using StorageBytes = std::function<const std::string&(const std::string& key, std::size_t min_bytes)>;

struct Storage {
  StorageType type;
  std::string key;
};

Storage persistent_storage(const PickleRef& p, const std::string& where) {
  if (!p || !p->is(Kind::persistent)) fail(where, "tensor without a storage");
  const PickleRef& id = p->items.at(0);
  if (!id->is(Kind::tuple) || id->items.size() < 5 || !id->items[0]->is(Kind::string) ||
      id->items[0]->text != "storage" || !id->items[1]->is(Kind::global) || !id->items[2]->is(Kind::string))
    fail(where, "unexpected persistent id (not a torch storage)");
  return {storage_type(id->items[1]->text, where), id->items[2]->text};
}

TensorData rebuild_tensor(const PickleRef& call, const StorageBytes& bytes_of, const std::string& where) {
  const PickleRef& args = call->args();
  if (!args->is(Kind::tuple) || args->items.size() < 4) fail(where, "_rebuild_tensor_v2 with too few arguments");
  Storage storage = persistent_storage(args->items[0], where);
  const int64_t offset = as_int(args->items[1], where, "storage offset");
  TensorData t;
  t.dtype = storage.type.dtype;
  t.shape = int_tuple(args->items[2], where, "size");
  std::vector<int64_t> stride = int_tuple(args->items[3], where, "stride");
  if (stride.size() != t.shape.size()) fail(where, "tensor size and stride differ in rank");
  if (offset < 0) fail(where, "negative storage offset");
  // Element count and the last element's index in the storage, with every
  // step checked: sizes, strides and offsets come from the file.
  constexpr int64_t kMaxElements = int64_t(1) << 32, kMaxIndex = int64_t(1) << 40;
  if (offset > kMaxIndex) fail(where, "storage offset implausibly large");
  int64_t n = 1, last = offset;
  for (std::size_t d = 0; d < t.shape.size(); ++d) {
    if (t.shape[d] < 0 || stride[d] < 0) fail(where, "negative tensor size or stride");
    if (t.shape[d] > kMaxElements || stride[d] > kMaxIndex) fail(where, "tensor size or stride implausibly large");
    if (__builtin_mul_overflow(n, t.shape[d], &n) || n > kMaxElements) fail(where, "tensor implausibly large");
    int64_t reach = 0;
    if (t.shape[d] > 0 &&
        (__builtin_mul_overflow(t.shape[d] - 1, stride[d], &reach) || __builtin_add_overflow(last, reach, &last)))
      fail(where, "tensor strides reach implausibly far");
  }
  if (n > 0 && last > kMaxIndex) fail(where, "tensor strides reach implausibly far");
  const std::string& data = bytes_of(storage.key, n ? std::size_t(last + 1) * storage.type.bytes : 0);
  t.values.resize(std::size_t(n));
  std::vector<int64_t> index(t.shape.size(), 0);
  for (int64_t i = 0; i < n; ++i) {
    int64_t e = offset;
    for (std::size_t d = 0; d < index.size(); ++d) e += index[d] * stride[d];
    t.values[std::size_t(i)] = element(t.dtype, data.data() + std::size_t(e) * storage.type.bytes);
    for (std::size_t d = index.size(); d-- > 0;) {
      if (++index[d] < t.shape[d]) break;
      index[d] = 0;
    }
  }
  return t;
}

bool is_tensor(const PickleRef& v) {
  return v && v->is(Kind::call) &&
         (v->callable()->text == "torch._utils._rebuild_tensor_v2" ||
          v->callable()->text == "torch._utils._rebuild_parameter");
}

const std::vector<std::pair<PickleRef, PickleRef>>* dict_entries(const PickleRef& v) {
  if (!v) return nullptr;
  if (v->is(Kind::dict)) return &v->entries;
  if (v->is(Kind::call) && v->callable()->text == "collections.OrderedDict")
    return v->build_state ? &v->build_state->entries : nullptr;
  return nullptr;
}

// The dict holding the tensors: the object itself, or one nested under a
// usual key. The search goes at most a few dicts deep: a pickle can make a
// dict that contains itself.
PickleRef find_state_dict(const PickleRef& root, int depth = 0) {
  constexpr int kMaxDepth = 6;
  const auto* entries = dict_entries(root);
  if (!entries || depth > kMaxDepth) return nullptr;
  for (const auto& [k, v] : *entries)
    if (is_tensor(v)) return root;
  for (const char* key : {"state_dict", "model", "model_state_dict", "net", "network", "module"})
    if (PickleRef nested = find_state_dict(dict_get(root, key), depth + 1)) return nested;
  for (const auto& [k, v] : *entries)
    if (PickleRef nested = find_state_dict(v, depth + 1)) return nested;
  return nullptr;
}

StateDict collect(const PickleRef& root, const StorageBytes& bytes_of, const std::string& path) {
  PickleRef dict = find_state_dict(root);
  if (!dict) fail(path, "no state dict (a dict of tensors) found in the checkpoint");
  StateDict out;
  for (const auto& [k, v] : *dict_entries(dict)) {
    if (!k->is(Kind::string) || !is_tensor(v)) continue;
    std::string name = k->text;
    if (name.rfind("module.", 0) == 0) name = name.substr(7);
    PickleRef tensor = v;
    if (tensor->callable()->text == "torch._utils._rebuild_parameter") tensor = tensor->args()->items.at(0);
    out[name] = rebuild_tensor(tensor, bytes_of, path + ": tensor '" + name + "'");
  }
  return out;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open file");
  return std::string(std::istreambuf_iterator<char>(in), {});
}

StateDict load_zip_checkpoint(const std::string& path) {
  int error = 0;
  std::unique_ptr<zip_t, decltype(&zip_close)> archive(zip_open(path.c_str(), ZIP_RDONLY, &error), &zip_close);
  if (!archive) fail(path, "cannot open as a zip checkpoint");
  auto read_entry = [&](const std::string& name, std::string& out) {
    zip_stat_t st;
    if (zip_stat(archive.get(), name.c_str(), 0, &st) != 0) return false;
    std::unique_ptr<zip_file_t, decltype(&zip_fclose)> f(zip_fopen(archive.get(), name.c_str(), 0), &zip_fclose);
    if (!f) fail(path, "cannot open member " + name);
    out.assign(st.size, '\0');
    if (zip_fread(f.get(), out.data(), st.size) != zip_int64_t(st.size)) fail(path, "truncated member " + name);
    return true;
  };
  std::string prefix;
  for (zip_int64_t i = 0; i < zip_get_num_entries(archive.get(), 0); ++i) {
    std::string name = zip_get_name(archive.get(), i, 0);
    if (name.size() >= 8 && name.substr(name.size() - 8) == "data.pkl") {
      prefix = name.substr(0, name.size() - 8);
      break;
    }
  }
  std::string pkl;
  if (!read_entry(prefix + "data.pkl", pkl)) fail(path, "zip checkpoint without data.pkl");
  std::size_t offset = 0;
  PickleRef root = parse_pickle(pkl, offset, path + ":data.pkl");
  std::map<std::string, std::string> storages;
  StorageBytes bytes_of = [&](const std::string& key, std::size_t min_bytes) -> const std::string& {
    auto it = storages.find(key);
    if (it == storages.end()) {
      std::string data;
      if (!read_entry(prefix + "data/" + key, data)) fail(path, "missing storage record data/" + key);
      it = storages.emplace(key, std::move(data)).first;
    }
    if (it->second.size() < min_bytes) fail(path, "storage data/" + key + " is shorter than its tensors");
    return it->second;
  };
  return collect(root, bytes_of, path);
}

StateDict load_legacy_checkpoint(const std::string& path, const std::string& bytes) {
  std::size_t offset = 0;
  PickleRef magic = parse_pickle(bytes, offset, path);
  PickleRef protocol = parse_pickle(bytes, offset, path);
  if (!protocol->is(Kind::integer) || protocol->integer != 1001)
    fail(path, "not a torch checkpoint (legacy protocol 1001 expected)");
  parse_pickle(bytes, offset, path);  // system info
  PickleRef root = parse_pickle(bytes, offset, path);
  PickleRef keys = parse_pickle(bytes, offset, path);
  if (!keys->is(Kind::list)) fail(path, "legacy checkpoint without its storage key list");
  // Storage element sizes come from the persistent ids; collect them first.
  std::map<std::string, std::size_t> element_bytes;
  std::function<void(const PickleRef&)> visit = [&](const PickleRef& v) {
    if (!v) return;
    if (v->is(Kind::persistent)) {
      Storage s = persistent_storage(v, path);
      element_bytes[s.key] = s.type.bytes;
      return;
    }
    for (const auto& i : v->items) visit(i);
    for (const auto& [k, x] : v->entries) visit(k), visit(x);
    visit(v->build_state);
  };
  visit(root);
  std::map<std::string, std::string> storages;
  for (const auto& k : keys->items) {
    if (!k->is(Kind::string)) fail(path, "storage key is not a string");
    if (bytes.size() - std::min(offset, bytes.size()) < 8) fail(path, "truncated storage " + k->text);
    int64_t count;
    std::memcpy(&count, bytes.data() + offset, 8);
    offset += 8;
    std::size_t size = element_bytes.count(k->text) ? element_bytes[k->text] : 4;
    if (count < 0 || uint64_t(count) * size > bytes.size() - offset) fail(path, "truncated storage " + k->text);
    storages[k->text] = bytes.substr(offset, std::size_t(count) * size);
    offset += std::size_t(count) * size;
  }
  (void)magic;
  StorageBytes bytes_of = [&](const std::string& key, std::size_t min_bytes) -> const std::string& {
    auto it = storages.find(key);
    if (it == storages.end()) fail(path, "missing storage " + key);
    if (it->second.size() < min_bytes) fail(path, "storage " + key + " is shorter than its tensors");
    return it->second;
  };
  return collect(root, bytes_of, path);
}

}  // namespace

int64_t TensorData::numel() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

PickleRef dict_get(const PickleRef& dict, const std::string& key) {
  const auto* entries = dict_entries(dict);
  if (!entries) return nullptr;
  for (const auto& [k, v] : *entries)
    if (k->is(Kind::string) && k->text == key) return v;
  return nullptr;
}

StateDict load_checkpoint(const std::string& path) {
  std::string bytes = read_file(path);
  if (bytes.size() >= 4 && bytes.compare(0, 4, "PK\x03\x04") == 0) {
    // A zip: a torch checkpoint, or an .npz of arrays.
    if (path.size() > 4 && path.substr(path.size() - 4) == ".npz") {
      StateDict out;
      for (auto& [name, a] : read_npz(path)) {
        if (a.values.empty() && a.size()) continue;
        TensorData t;
        t.dtype = "float64";
        for (std::size_t d : a.shape) t.shape.push_back(int64_t(d));
        t.values.assign(a.values.begin(), a.values.end());
        out[name] = std::move(t);
      }
      return out;
    }
    return load_zip_checkpoint(path);
  }
  if (bytes.size() >= 2 && uint8_t(bytes[0]) == 0x80) return load_legacy_checkpoint(path, bytes);
  fail(path, "not a PyTorch checkpoint (neither zip nor legacy pickle)");
}

PickleRef load_pickle_file(const std::string& path) {
  std::string bytes = read_file(path);
  std::size_t offset = 0;
  return parse_pickle(bytes, offset, path);
}

NpyArray numpy_array(const PickleRef& v, const std::string& where) {
  // _reconstruct(ndarray, (0,), b'b') then BUILD (version, shape, dtype, fortran, data).
  if (!v || !v->is(Kind::call) || v->callable()->text != "numpy.core.multiarray._reconstruct" || v->items.size() < 3)
    fail(where, "not a numpy array");
  const PickleRef& state = v->items[2];
  if (!state->is(Kind::tuple) || state->items.size() < 5) fail(where, "numpy array without its state");
  std::vector<int64_t> shape = int_tuple(state->items[1], where, "array shape");
  const PickleRef& dtype = state->items[2];
  if (!dtype->is(Kind::call) || dtype->callable()->text != "numpy.dtype" || !dtype->args()->is(Kind::tuple) ||
      dtype->args()->items.empty() || !dtype->args()->items[0]->is(Kind::string))
    fail(where, "numpy array with an unknown dtype");
  std::string code = dtype->args()->items[0]->text;  // "f8", "f4", "i8", ...
  char order = '<';
  if (dtype->items.size() > 2 && dtype->items[2]->is(Kind::tuple) && dtype->items[2]->items.size() > 1 &&
      dtype->items[2]->items[1]->is(Kind::string) && !dtype->items[2]->items[1]->text.empty())
    order = dtype->items[2]->items[1]->text[0];
  if (order == '|') order = '<';
  const bool fortran = state->items[3]->is(Kind::boolean) && state->items[3]->boolean;
  const PickleRef& data = state->items[4];
  if (!data->is(Kind::bytes) && !data->is(Kind::string)) fail(where, "numpy array data is not raw bytes");
  // Reuse the strict .npy parser: build the equivalent header.
  std::string dims;
  for (int64_t d : shape) dims += std::to_string(d) + ",";
  std::string header = "{'descr': '" + std::string(1, order) + code + "', 'fortran_order': " +
                       (fortran ? "True" : "False") + ", 'shape': (" + dims + "), }";
  std::string npy = std::string("\x93NUMPY\x02\x00", 8);
  uint32_t len = uint32_t(header.size());
  npy.append(reinterpret_cast<const char*>(&len), 4);
  npy += header + data->text;
  return parse_npy(npy, where);
}

}  // namespace vkm::formats
