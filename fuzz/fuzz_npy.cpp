/// @file
/// @brief libFuzzer harness: a NumPy .npy array, the format of the comma2k19 segments' arrays
/// (io::detail::parse_npy, private to io: the comma2k19 reader reads each array through it).
#include <string>

#include "fuzz_input.hpp"
#include "nav4d/core/error.hpp"
#include "npy.hpp"

NAV4D_FUZZ_TARGET((void)nav4d::io::detail::parse_npy(std::string(reinterpret_cast<const char*>(data), size),
                                                     "array.npy"))
