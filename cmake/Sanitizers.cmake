# NAV4D_SANITIZE="address;undefined" builds every nav4d target with those sanitizers.
add_library(nav4d_sanitizers INTERFACE)
if(NAV4D_SANITIZE)
  list(JOIN NAV4D_SANITIZE "," nav4d_sanitize_list)
  target_compile_options(nav4d_sanitizers INTERFACE
    -fsanitize=${nav4d_sanitize_list} -fno-omit-frame-pointer -fno-sanitize-recover=all)
  target_link_options(nav4d_sanitizers INTERFACE -fsanitize=${nav4d_sanitize_list})
  message(STATUS "nav4d: sanitizers ${nav4d_sanitize_list}")
endif()
