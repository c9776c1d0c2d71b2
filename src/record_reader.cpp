// The layer record's number parser for python/granwave/io.py (loaded with ctypes):
// the blocks of a fix ave/time mode vector file as LAMMPS writes them, "step n_rows"
// then n_rows lines "index v_1 .. v_n_cols", each field followed by one space or
// the line end. Anything else is declined (-1), and the Python reader reads the file
// line by line and names the fault. Each number is parsed with std::from_chars, the
// nearest double to the decimal, as numpy's parser and Python's float() give.

#include <cerrno>
#include <charconv>
#include <cstring>
#include <fcntl.h>
#include <unistd.h>
#include <vector>

namespace {

// a field: one or more bytes above the space, no '#'
inline bool is_field_byte(char c) { return static_cast<unsigned char>(c) > 32 && c != '#'; }

// from_chars takes "inf", "nan" and decimals with an optional '-': the fields LAMMPS prints
inline bool parse_field(const char *b, const char *e, double &v) {
  const auto r = std::from_chars(b, e, v, std::chars_format::general);
  return r.ec == std::errc() && r.ptr == e;
}

struct Layout {
  long long n_rows, n_cols;
  long long line = 0;        // line of the block: 0 the header, 1..n_rows the rows
  long long fields = 0;      // fields of the open line
  long long expected() const { return line == 0 ? 2 : n_cols + 1; }
};

// Parse the whole lines of [p, e); -1 on a fault, else the numbers written.
long long parse_lines(const char *p, const char *e, Layout &lay, double *out, long long room) {
  long long n = 0;
  while (p < e) {
    const char *f = p;
    while (p < e && is_field_byte(*p)) ++p;
    if (p == f || p == e) return -1;      // an empty field, or a fault byte ('#' or control)
    if (n == room) return -1;
    if (!parse_field(f, p, out[n])) return -1;
    ++n;
    ++lay.fields;
    if (*p == '\n') {
      if (lay.fields != lay.expected()) return -1;
      lay.fields = 0;
      lay.line = lay.line == lay.n_rows ? 0 : lay.line + 1;
    } else if (*p != ' ') {
      return -1;
    }
    ++p;
    if (*(p - 1) == ' ' && (p == e || !is_field_byte(*p))) return -1;  // a space not followed by a field
  }
  return n;
}

}  // namespace

extern "C" {

// Numbers of the file `path` from byte `start` (the first block header) to its end, read
// `piece` bytes at a time, into out (room for `capacity`); their count, or -1 when the text
// is not whole blocks of n_rows rows of n_cols + 1 fields ending in a line end (or cannot
// be read).
long long granwave_read_record(const char *path, long long start, long long n_rows, long long n_cols,
                               long long piece_bytes, double *out, long long capacity) {
  if (n_rows <= 0 || n_cols <= 0 || piece_bytes <= 0 || start < 0) return -1;
  const int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  const size_t piece = static_cast<size_t>(piece_bytes);
  std::vector<char> buf(piece);
  size_t have = 0;            // bytes in buf: the carried partial line, then what was read
  long long n = 0;
  Layout lay{n_rows, n_cols};
  off_t at = static_cast<off_t>(start);
  for (;;) {
    if (buf.size() - have < piece) buf.resize(have + piece);
    const ssize_t got = pread(fd, buf.data() + have, piece, at);
    if (got < 0) {
      if (errno == EINTR) continue;
      n = -1;
      break;
    }
    if (got == 0) {
      if (have != 0) n = -1;   // the last line has no line end
      break;
    }
    at += got;
    have += static_cast<size_t>(got);
    const char *b = buf.data();
    const char *nl = static_cast<const char *>(memrchr(b, '\n', have));
    if (nl == nullptr) continue;        // no whole line yet
    const char *end = nl + 1;
    const long long m = parse_lines(b, end, lay, out + n, capacity - n);
    if (m < 0) {
      n = -1;
      break;
    }
    n += m;
    have = static_cast<size_t>(buf.data() + have - end);
    std::memmove(buf.data(), end, have);
  }
  close(fd);
  if (n >= 0 && (lay.line != 0 || lay.fields != 0)) n = -1;   // not whole blocks
  return n;
}
}
