/* -*- c++ -*- ----------------------------------------------------------
   granwave - helpers of the LIGGGHTS glue: LIGGGHTS 3.8 has neither
   LAMMPS' fmt-style error->all() nor utils::is_double(), so messages are
   formatted here ("{}" placeholders, as in the LAMMPS styles) and numbers
   parsed strictly (never atof's silent 0 or a truncated number).
------------------------------------------------------------------------- */

#ifndef GRANWAVE_LIGGGHTS_H
#define GRANWAVE_LIGGGHTS_H

#include "error.h"
#include "lammps.h"

#include <mpi.h>
#include <cstdio>

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>
#include <string>

namespace granwave_liggghts {

inline void format_into(std::ostringstream &os, const char *f) { os << f; }

template <class T, class... Rest>
void format_into(std::ostringstream &os, const char *f, const T &value, const Rest &...rest)
{
  const char *p = std::strstr(f, "{}");
  if (!p) {
    os << f;
    return;
  }
  os.write(f, p - f);
  os << value;
  format_into(os, p + 2, rest...);
}

// "{}" replaced by the arguments in turn (doubles with 10 significant digits)
template <class... Args> std::string format(const char *f, const Args &...args)
{
  std::ostringstream os;
  os.precision(10);
  format_into(os, f, args...);
  return os.str();
}

// error->all with a formatted message (every rank calls it, as error->all)
template <class... Args>
[[noreturn]] void fail(LAMMPS_NS::Error *error, const char *file, int line, const char *f, const Args &...args)
{
  error->all(file, line, format(f, args...).c_str());
  std::abort();    // not reached: Error::all ends the run
}

// error->one with a formatted message, for an error only one rank sees (a
// contact).  LIGGGHTS' Error::one aborts without flushing the screen and the
// log, so its message can be lost: written and flushed here, then MPI_Abort.
template <class... Args>
[[noreturn]] void fail_one(LAMMPS_NS::LAMMPS *lmp, const char *file, int line, const char *f, const Args &...args)
{
  int me = 0;
  MPI_Comm_rank(lmp->world, &me);
  const std::string msg = format(f, args...);
  for (FILE *out : {lmp->screen, lmp->logfile})
    if (out) {
      fprintf(out, "ERROR on proc %d: %s (%s:%d)\n", me, msg.c_str(), file, line);
      fflush(out);
    }
  MPI_Abort(lmp->world, 1);
  std::abort();    // not reached
}

inline bool parse_double(const char *text, double &value)
{
  if (!text || !*text) return false;
  errno = 0;
  char *end = nullptr;
  value = std::strtod(text, &end);
  return end && *end == '\0' && end != text && errno != ERANGE && std::isfinite(value);
}

inline bool parse_int(const char *text, int &value)
{
  if (!text || !*text) return false;
  errno = 0;
  char *end = nullptr;
  const long v = std::strtol(text, &end, 10);
  if (!end || *end != '\0' || end == text || errno == ERANGE || v < INT_MIN || v > INT_MAX) return false;
  value = (int) v;
  return true;
}

inline double number(LAMMPS_NS::Error *error, const char *style, const char *name, const char *text)
{
  double v = 0.0;
  if (!parse_double(text, v))
    fail(error, __FILE__, __LINE__, "{}: {} must be a finite number, got '{}'", style, name, text ? text : "");
  return v;
}

inline int integer(LAMMPS_NS::Error *error, const char *style, const char *name, const char *text)
{
  int v = 0;
  if (!parse_int(text, v))
    fail(error, __FILE__, __LINE__, "{}: {} must be an integer within the range of an int, got '{}'", style,
         name, text ? text : "");
  return v;
}

}    // namespace granwave_liggghts

#endif
