/* ----------------------------------------------------------------------
   granwave - strict parsing of command arguments, shared by the styles:
   any string gives either a value or an error naming the style, the
   argument and the reason (never an uncaught exception, never silently inf
   or a truncated number as atof() gives on older LAMMPS).
------------------------------------------------------------------------- */

#ifndef GRANWAVE_ARGS_H
#define GRANWAVE_ARGS_H

#include "error.h"
#include "utils.h"

#include <cerrno>
#include <climits>
#include <cmath>
#include <cstdlib>

namespace granwave_args {

// false for text that is not a number, and for values outside the normal
// range of a double (overflow, or a denormal: strtod reports both as ERANGE)
inline bool parse_double(const char *text, double &value)
{
  if (!text || !LAMMPS_NS::utils::is_double(text)) return false;
  errno = 0;
  char *end = nullptr;
  value = strtod(text, &end);
  return end && *end == '\0' && errno != ERANGE && std::isfinite(value);
}

// false for text that is not an integer within the range of an int
inline bool parse_int(const char *text, int &value)
{
  if (!text || !LAMMPS_NS::utils::is_integer(text)) return false;
  errno = 0;
  char *end = nullptr;
  const long v = strtol(text, &end, 10);
  if (!end || *end != '\0' || errno == ERANGE || v < INT_MIN || v > INT_MAX) return false;
  value = (int) v;
  return true;
}

// the value of argument `name` of `style`, or an error that says why not
inline double number(LAMMPS_NS::Error *error, const char *style, const char *name, const char *text)
{
  double v = 0.0;
  if (!text || !LAMMPS_NS::utils::is_double(text))
    error->all(FLERR, "{}: {} must be a number, got '{}'", style, name, text ? text : "");
  if (!parse_double(text, v))
    error->all(FLERR,
               "{}: {} must be a finite number within the normal range of a double (no overflow, "
               "no denormal), got '{}'",
               style, name, text);
  return v;
}

inline int integer(LAMMPS_NS::Error *error, const char *style, const char *name, const char *text)
{
  int v = 0;
  if (!parse_int(text, v))
    error->all(FLERR, "{}: {} must be an integer within the range of an int, got '{}'", style, name,
               text ? text : "");
  return v;
}

}    // namespace granwave_args

#endif
