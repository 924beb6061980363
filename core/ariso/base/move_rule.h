// Which hanging-vertex moves the conforming step accepts (conform.h).
#pragma once

namespace ariso {

// When a hanging vertex may move onto a vertex whose sign differs for some
// isovalue of the band (conform.h). `kChecked` is the default; the others
// are there to compare against.
enum class MoveRule {
  kChecked,  // allowed where the elements around it stay manifold for every isovalue of the band
  kStrict,   // only moves between vertices both <= lo or both > hi
  kPaper,    // every move (the paper's; may give non-manifold edges)
};

}  // namespace ariso
