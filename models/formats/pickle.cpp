#include "models/formats/pickle.hpp"

#include <cstring>
#include <unordered_map>

#include "models/formats/npz.hpp"

namespace vkm::formats {
namespace {

using Kind = PickleValue::Kind;

PickleRef make(Kind k) {
  auto v = std::make_shared<PickleValue>();
  v->kind = k;
  return v;
}

struct Reader {
  const std::string& bytes;
  std::size_t& pos;
  const std::string& where;

  [[noreturn]] void fail(const std::string& what) const {
    throw FormatError(where + ": pickle at byte " + std::to_string(pos) + ": " + what);
  }
  void need(std::size_t n) const {
    if (pos > bytes.size() || bytes.size() - pos < n) fail("truncated");
  }
  uint8_t u8() {
    need(1);
    return uint8_t(bytes[pos++]);
  }
  template <class T>
  T little() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, bytes.data() + pos, sizeof(T));
    pos += sizeof(T);
    return v;
  }
  std::string take(std::size_t n) {
    need(n);
    std::string s = bytes.substr(pos, n);
    pos += n;
    return s;
  }
  std::string line() {
    std::size_t end = bytes.find('\n', pos);
    if (end == std::string::npos) fail("unterminated text line");
    std::string s = bytes.substr(pos, end - pos);
    pos = end + 1;
    return s;
  }
};

// _codecs.encode(text, "latin1"): how Python 3 stores bytes (numpy's raw array
// data) in a protocol-2 pickle. The UTF-8 text holds code points 0..255, one per byte.
PickleRef latin1_bytes(const PickleRef& args, Reader& in) {
  if (!args->is(Kind::tuple) || args->items.size() != 2 || !args->items[0]->is(Kind::string) ||
      !args->items[1]->is(Kind::string) || (args->items[1]->text != "latin1" && args->items[1]->text != "latin-1"))
    in.fail("_codecs.encode is only accepted as encode(text, 'latin1')");
  const std::string& utf8 = args->items[0]->text;
  PickleRef out = make(Kind::bytes);
  for (std::size_t i = 0; i < utf8.size(); ++i) {
    const uint8_t c = uint8_t(utf8[i]);
    if (c < 0x80) {
      out->text.push_back(char(c));
    } else if ((c & 0xe0) == 0xc0 && i + 1 < utf8.size()) {
      const uint32_t cp = ((c & 0x1fu) << 6) | (uint8_t(utf8[++i]) & 0x3fu);
      if (cp > 0xff) in.fail("latin-1 text with a code point above 255");
      out->text.push_back(char(cp));
    } else {
      in.fail("latin-1 text with a code point above 255");
    }
  }
  return out;
}

}  // namespace

const std::set<std::string>& default_allowed_globals() {
  static const std::set<std::string> allowed = {
      "collections.OrderedDict",
      "torch._utils._rebuild_tensor_v2",
      "torch._utils._rebuild_parameter",
      "torch.FloatStorage",
      "torch.DoubleStorage",
      "torch.HalfStorage",
      "torch.LongStorage",
      "torch.IntStorage",
      "torch.ShortStorage",
      "torch.CharStorage",
      "torch.ByteStorage",
      "torch.BoolStorage",
      "numpy.core.multiarray._reconstruct",
      "numpy.core.multiarray.scalar",
      "numpy.ndarray",
      "numpy.dtype",
      "_codecs.encode",  // Python 3 writing bytes at protocol 2: evaluated here as data, see latin1_bytes
  };
  return allowed;
}

PickleRef parse_pickle(const std::string& bytes, std::size_t& offset, const std::string& where,
                       const std::set<std::string>& allowed) {
  Reader in{bytes, offset, where};
  // Memo references (DUP, GET) can put a container inside itself; the values
  // are reference counted, so such a cycle would never be freed. Every
  // insertion checks that the container is not reachable from the value,
  // within a budget of visited nodes for the whole pickle.
  std::size_t visit_budget = std::size_t(1) << 22;  // a ResNet-50 checkpoint needs about 10^4
  auto reaches = [&](const PickleRef& from, const PickleValue* target) {
    std::vector<const PickleValue*> todo{from.get()};
    std::set<const PickleValue*> seen;
    while (!todo.empty()) {
      const PickleValue* v = todo.back();
      todo.pop_back();
      if (!v || !seen.insert(v).second) continue;
      if (v == target) return true;
      if (visit_budget-- == 0) in.fail("too many shared references to check");
      for (const PickleRef& c : v->items) todo.push_back(c.get());
      for (const auto& [k, x] : v->entries) todo.push_back(k.get()), todo.push_back(x.get());
      todo.push_back(v->build_state.get());
    }
    return false;
  };
  auto insert_check = [&](const PickleRef& container, const PickleRef& value) {
    if (reaches(value, container.get())) in.fail("a container would contain itself (a reference cycle)");
  };
  std::vector<PickleRef> stack;
  std::vector<std::size_t> marks;
  // Keyed by index, not a vector: LONG_BINPUT may name any 32-bit index, and
  // a vector sized by it would be gigabytes for a few bytes of input.
  std::unordered_map<std::size_t, PickleRef> memo;
  auto pop = [&]() {
    if (stack.empty() || (!marks.empty() && stack.size() <= marks.back())) in.fail("stack underflow");
    PickleRef v = stack.back();
    stack.pop_back();
    return v;
  };
  auto top = [&]() -> PickleRef& {
    if (stack.empty()) in.fail("stack underflow");
    return stack.back();
  };
  auto pop_mark = [&]() {
    if (marks.empty()) in.fail("no MARK");
    std::size_t m = marks.back();
    marks.pop_back();
    std::vector<PickleRef> items(stack.begin() + std::ptrdiff_t(m), stack.end());
    stack.resize(m);
    return items;
  };
  auto memo_put = [&](std::size_t index) { memo[index] = top(); };
  auto memo_get = [&](std::size_t index) {
    const auto it = memo.find(index);
    if (it == memo.end() || !it->second) in.fail("memo entry " + std::to_string(index) + " missing");
    stack.push_back(it->second);
  };
  auto push_global = [&](const std::string& module, const std::string& name) {
    std::string full = module + "." + name;
    if (module == "__builtin__" || module == "builtins") full = "builtins." + name;
    if (!allowed.count(full))
      throw FormatError(where + ": refused to load: the pickle names the global '" + full +
                        "', which is not a tensor, storage, array or state-dict type (nothing was executed)");
    PickleRef g = make(Kind::global);
    g->text = full;
    stack.push_back(g);
  };
  auto set_items = [&](PickleRef& target, const std::vector<PickleRef>& kv) {
    if (kv.size() % 2) in.fail("odd number of dict items");
    PickleRef d = target;
    if (d->is(Kind::call)) {  // an OrderedDict() being filled: keep its items on the call node
      if (!d->build_state) d->build_state = make(Kind::dict);
      d = d->build_state;
    }
    if (!d->is(Kind::dict)) in.fail("SETITEM(S) on a non-dict");
    for (std::size_t i = 0; i < kv.size(); i += 2) {
      insert_check(target, kv[i]), insert_check(target, kv[i + 1]);
      d->entries.push_back({kv[i], kv[i + 1]});
    }
  };

  while (true) {
    const uint8_t op = in.u8();
    switch (op) {
      case 0x80: {  // PROTO
        uint8_t proto = in.u8();
        if (proto > 5) in.fail("unsupported pickle protocol " + std::to_string(proto));
        break;
      }
      case 0x95: in.little<uint64_t>(); break;  // FRAME: framing is transparent here
      case '.': {                                // STOP
        if (stack.size() != 1) in.fail("stack not empty at STOP");
        return stack.back();
      }
      case '(': marks.push_back(stack.size()); break;  // MARK
      case ')': stack.push_back(make(Kind::tuple)); break;
      case ']': stack.push_back(make(Kind::list)); break;
      case '}': stack.push_back(make(Kind::dict)); break;
      case 'N': stack.push_back(make(Kind::none)); break;
      case 0x88: case 0x89: {  // NEWTRUE, NEWFALSE
        PickleRef b = make(Kind::boolean);
        b->boolean = op == 0x88;
        stack.push_back(b);
        break;
      }
      case 'J': case 'K': case 'M': {  // BININT, BININT1, BININT2
        PickleRef v = make(Kind::integer);
        v->integer = op == 'J' ? in.little<int32_t>() : op == 'K' ? in.u8() : in.little<uint16_t>();
        stack.push_back(v);
        break;
      }
      case 0x8a: case 0x8b: {  // LONG1, LONG4: little-endian two's complement
        uint32_t n = op == 0x8a ? in.u8() : in.little<uint32_t>();
        if (n > 8) {
          // Larger than 64 bits: only the legacy magic number is, and its value is not needed.
          in.take(n);
          PickleRef v = make(Kind::integer);
          v->integer = INT64_MAX;
          stack.push_back(v);
          break;
        }
        std::string b = in.take(n);
        uint64_t u = 0;
        for (uint32_t i = 0; i < n; ++i) u |= uint64_t(uint8_t(b[i])) << (8 * i);
        if (n > 0 && n < 8 && (uint8_t(b[n - 1]) & 0x80)) u |= ~uint64_t(0) << (8 * n);
        PickleRef v = make(Kind::integer);
        v->integer = int64_t(u);
        stack.push_back(v);
        break;
      }
      case 'G': {  // BINFLOAT, big-endian
        uint64_t u = 0;
        std::string b = in.take(8);
        for (int i = 0; i < 8; ++i) u = (u << 8) | uint8_t(b[i]);
        PickleRef v = make(Kind::floating);
        std::memcpy(&v->floating, &u, 8);
        stack.push_back(v);
        break;
      }
      case 'X': case 0x8c: case 0x8d: {  // BINUNICODE, SHORT_BINUNICODE, BINUNICODE8
        uint64_t n = op == 'X' ? in.little<uint32_t>() : op == 0x8c ? in.u8() : in.little<uint64_t>();
        PickleRef v = make(Kind::string);
        v->text = in.take(std::size_t(n));
        stack.push_back(v);
        break;
      }
      case 'T': case 'U': {  // BINSTRING, SHORT_BINSTRING (Python 2 str, read as latin-1 bytes)
        uint32_t n = op == 'T' ? in.little<uint32_t>() : in.u8();
        PickleRef v = make(Kind::string);
        v->text = in.take(n);
        stack.push_back(v);
        break;
      }
      case 'B': case 'C': case 0x8e: {  // BINBYTES, SHORT_BINBYTES, BINBYTES8
        uint64_t n = op == 'B' ? in.little<uint32_t>() : op == 'C' ? in.u8() : in.little<uint64_t>();
        PickleRef v = make(Kind::bytes);
        v->text = in.take(std::size_t(n));
        stack.push_back(v);
        break;
      }
      case 'q': memo_put(in.u8()); break;                       // BINPUT
      case 'r': memo_put(in.little<uint32_t>()); break;         // LONG_BINPUT
      case 0x94: memo_put(memo.size()); break;                   // MEMOIZE
      case 'h': memo_get(in.u8()); break;                       // BINGET
      case 'j': memo_get(in.little<uint32_t>()); break;         // LONG_BINGET
      case 't': {                                                // TUPLE
        PickleRef t = make(Kind::tuple);
        t->items = pop_mark();
        stack.push_back(t);
        break;
      }
      case 0x85: case 0x86: case 0x87: {  // TUPLE1..3
        std::size_t n = op - 0x84;
        PickleRef t = make(Kind::tuple);
        t->items.resize(n);
        for (std::size_t i = n; i-- > 0;) t->items[i] = pop();
        stack.push_back(t);
        break;
      }
      case 'l': {  // LIST
        PickleRef l = make(Kind::list);
        l->items = pop_mark();
        stack.push_back(l);
        break;
      }
      case 'd': {  // DICT
        PickleRef d = make(Kind::dict);
        std::vector<PickleRef> kv = pop_mark();
        set_items(d, kv);
        stack.push_back(d);
        break;
      }
      case 'a': {  // APPEND
        PickleRef v = pop();
        if (!top()->is(Kind::list)) in.fail("APPEND to a non-list");
        insert_check(top(), v);
        top()->items.push_back(v);
        break;
      }
      case 'e': {  // APPENDS
        std::vector<PickleRef> items = pop_mark();
        if (!top()->is(Kind::list)) in.fail("APPENDS to a non-list");
        for (const PickleRef& v : items) insert_check(top(), v);
        top()->items.insert(top()->items.end(), items.begin(), items.end());
        break;
      }
      case 's': {  // SETITEM
        PickleRef value = pop(), key = pop();
        set_items(top(), {key, value});
        break;
      }
      case 'u': {  // SETITEMS
        std::vector<PickleRef> kv = pop_mark();
        set_items(top(), kv);
        break;
      }
      case 'c': {  // GLOBAL "module\nname\n"
        std::string module = in.line(), name = in.line();
        push_global(module, name);
        break;
      }
      case 0x93: {  // STACK_GLOBAL
        PickleRef name = pop(), module = pop();
        if (!name->is(Kind::string) || !module->is(Kind::string)) in.fail("STACK_GLOBAL needs two strings");
        push_global(module->text, name->text);
        break;
      }
      case 'R': case 0x81: {  // REDUCE, NEWOBJ: recorded, never called
        PickleRef args = pop(), callable = pop();
        if (!callable->is(Kind::global)) in.fail("call of something that is not an allowed global");
        if (callable->text == "_codecs.encode") {
          stack.push_back(latin1_bytes(args, in));
          break;
        }
        PickleRef call = make(Kind::call);
        call->items = {callable, args};
        stack.push_back(call);
        break;
      }
      case 'b': {  // BUILD: state for the object below (dict metadata, ndarray contents)
        PickleRef state = pop();
        PickleRef& obj = top();
        if (obj->is(Kind::call) && obj->callable()->text == "collections.OrderedDict") break;  // _metadata
        insert_check(obj, state);
        obj->items.push_back(state);
        break;
      }
      case 'Q': {  // BINPERSID
        PickleRef id = pop();
        PickleRef p = make(Kind::persistent);
        p->items = {id};
        stack.push_back(p);
        break;
      }
      case '0': pop(); break;  // POP
      case '2': stack.push_back(top()); break;  // DUP
      default: {
        char hex[8];
        std::snprintf(hex, sizeof hex, "0x%02x", op);
        in.fail(std::string("unsupported pickle opcode ") + hex);
      }
    }
  }
}

}  // namespace vkm::formats
