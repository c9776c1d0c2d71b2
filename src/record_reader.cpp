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
  // a block header's fields and each row's index go to the frame, the rest to the data
  bool to_frame() const { return line == 0 || fields == 0; }
};

struct Sink {
  double *data, *frame;
  long long n_data = 0, n_frame = 0, data_room, frame_room;
};

// Parse the whole lines of [p, e) into the sink; false on a fault.
bool parse_lines(const char *p, const char *e, Layout &lay, Sink &out) {
  while (p < e) {
    const char *f = p;
    while (p < e && is_field_byte(*p)) ++p;
    if (p == f || p == e) return false;   // an empty field, or a fault byte ('#' or control)
    if (lay.fields == lay.expected()) return false;
    double *slot;
    if (lay.to_frame()) {
      if (out.n_frame == out.frame_room) return false;
      slot = out.frame + out.n_frame++;
    } else {
      if (out.n_data == out.data_room) return false;
      slot = out.data + out.n_data++;
    }
    if (!parse_field(f, p, *slot)) return false;
    ++lay.fields;
    if (*p == '\n') {
      if (lay.fields != lay.expected()) return false;
      lay.fields = 0;
      lay.line = lay.line == lay.n_rows ? 0 : lay.line + 1;
    } else if (*p != ' ') {
      return false;
    }
    ++p;
    if (*(p - 1) == ' ' && (p == e || !is_field_byte(*p))) return false;  // a space not followed by a field
  }
  return true;
}

}  // namespace

extern "C" {

// The blocks of the file `path` from byte `start` (the first block header) to its end, read
// `piece_bytes` at a time: each block's step, row count and row indices into frame (room for
// frame_room numbers), its n_rows x n_cols values into data (data_room); the count of blocks,
// or -1 when the text is not whole blocks of n_rows rows of n_cols + 1 fields ending in a line
// end (or cannot be read).
long long granwave_read_record(const char *path, long long start, long long n_rows, long long n_cols,
                               long long piece_bytes, double *data, long long data_room, double *frame,
                               long long frame_room) {
  if (n_rows <= 0 || n_cols <= 0 || piece_bytes <= 0 || start < 0) return -1;
  const int fd = open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  const size_t piece = static_cast<size_t>(piece_bytes);
  std::vector<char> buf(piece);
  size_t have = 0;            // bytes in buf: the carried partial line, then what was read
  bool ok = true;
  Layout lay{n_rows, n_cols};
  Sink out{data, frame, 0, 0, data_room, frame_room};
  off_t at = static_cast<off_t>(start);
  for (;;) {
    if (buf.size() - have < piece) buf.resize(have + piece);
    const ssize_t got = pread(fd, buf.data() + have, piece, at);
    if (got < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    if (got == 0) {
      ok = have == 0;          // else the last line has no line end
      break;
    }
    at += got;
    have += static_cast<size_t>(got);
    const char *b = buf.data();
    const char *nl = static_cast<const char *>(memrchr(b, '\n', have));
    if (nl == nullptr) continue;        // no whole line yet
    const char *end = nl + 1;
    if (!parse_lines(b, end, lay, out)) {
      ok = false;
      break;
    }
    have = static_cast<size_t>(buf.data() + have - end);
    std::memmove(buf.data(), end, have);
  }
  close(fd);
  const long long per_block = 2 + n_rows;
  if (!ok || lay.line != 0 || lay.fields != 0 || out.n_frame % per_block != 0) return -1;   // not whole blocks
  return out.n_frame / per_block;
}
}
