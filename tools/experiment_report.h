#pragma once
// Writing `switchdyn experiment`'s report into a results file that also holds prose (such as
// docs/results.md): the generated tables sit below a marker line, each block's section headed
// "### NAME ...". A rerun replaces the sections it made (all of them, or the one of --only) and
// leaves the prose above the marker and the other sections as they were.

#include <string>

namespace switchdyn {

// The line below which a results file's sections are the experiment's.
constexpr const char* kGeneratedMarker =
    "<!-- switchdyn experiment: the sections below are generated; rerunning it replaces them -->";

// `existing` (the file's text, empty when none) with `generated` (the report's "### " sections)
// merged in: without the marker, the generated text alone; with it, every generated section
// replaces the section of the same heading line below the marker, or is appended when none
// has it.
std::string merge_generated_sections(const std::string& existing, const std::string& generated);

}  // namespace switchdyn
