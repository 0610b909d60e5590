# Warning flags live on an INTERFACE target that every nav4d target links PRIVATE.
add_library(nav4d_warnings INTERFACE)
target_compile_options(nav4d_warnings INTERFACE
  -Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wsign-conversion -Wnon-virtual-dtor
  -Wold-style-cast -Wcast-align -Woverloaded-virtual -Wnull-dereference -Wdouble-promotion
  $<$<BOOL:${NAV4D_WERROR}>:-Werror>)
