/* -*- c++ -*- ----------------------------------------------------------
   granwave - LIGGGHTS 3.8 fix write/array: write a compute's global array
   every N steps in the file format of LAMMPS' fix ave/time mode vector
   (what granwave.io reads), with a printf format: LIGGGHTS' fix ave/time
   writes %g, 6 digits, too few for a wave on a pre-stressed packing.

     fix ID group write/array N c_ID file FILE [format " %.12g"]
------------------------------------------------------------------------- */

#ifdef FIX_CLASS

FixStyle(write/array,FixGranwaveWriteArray)

#else

#ifndef GRANWAVE_LIGGGHTS_FIX_WRITE_ARRAY_H
#define GRANWAVE_LIGGGHTS_FIX_WRITE_ARRAY_H

#include "fix.h"

#include <cstdio>
#include <string>

namespace LAMMPS_NS {

class FixGranwaveWriteArray : public Fix {
 public:
  FixGranwaveWriteArray(class LAMMPS *, int, char **);
  ~FixGranwaveWriteArray();
  int setmask();
  void init();
  void setup(int);
  void end_of_step();

 private:
  std::string id_compute, format;
  class Compute *compute;
  FILE *fp;
  bigint last_written;
};

}

#endif
#endif
