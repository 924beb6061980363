// The working memory of a computation, as estimated before it runs
// (work_estimate.h) and as measured: value types shared by the estimate, the
// stats (extract_stats.h) and the service's response header.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace ariso {

// What a computation touches, counted: the terms of its estimate (0 where
// they do not apply).
struct WorkTerms {
  int64_t vertices = 0;       // grid vertices (of a lift: all layers)
  int64_t active_cubes = 0;   // cubes the band crosses
  int64_t rough_cubes_4 = 0;  // of those, in rough groups of 4^D and 8^D cubes (band_survey.h)
  int64_t rough_cubes_8 = 0;
  int64_t iso_vertices = 0;  // full resolution's vertices and simplices at the isovalue
  int64_t iso_simplices = 0;
  int64_t roi_cubes = 0;     // cubes of the region of interest (unit cubes, every one)
  int64_t cut_elements = 0;  // a cached partition: its active elements the isovalue cuts, its cuttable edges
  int64_t edges = 0;
  int64_t tets = 0;  // cached tetrahedra: all, and those the slice can cut (their w range holds its time)
  int64_t slice_tets = 0;
  int64_t lift_bytes = 0;  // an interval volume's lift of the samples
};

struct WorkEstimate {
  int64_t bytes = 0;  // on top of the volume and what the caches hold
  // "full", "cold" (flags, partition and extraction), "from partition"
  // (the partition cached) or "from tetrahedra" (the 4D isosurface cached).
  std::string kind;
  WorkTerms terms;
  // From a survey: the same query at full resolution (0 when not known).
  int64_t full_resolution_bytes = 0;
};

}  // namespace ariso
