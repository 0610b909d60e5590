/// @file
/// @brief libFuzzer harness: the files `nav4d report` reads back from a run folder: summary.json
/// (runfolder::run_summary_from_json) and gnss_fixes.csv (gnss::read_fixes_csv).
#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "nav4d/core/json_file.hpp"
#include "nav4d/gnss/gnss_inertial.hpp"
#include "nav4d/runfolder/run_summary.hpp"

using nav4d::fuzz::as_file;

NAV4D_FUZZ_TARGET({
  const auto summary = as_file(data, size, "summary.json");
  try {
    (void)nav4d::runfolder::run_summary_from_json(nav4d::read_json(summary), summary.string());
  } catch (const nav4d::Error&) {
  }
  (void)nav4d::gnss::read_fixes_csv(as_file(data, size, "gnss_fixes.csv"));
})
