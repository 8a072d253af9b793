# embed_bytes.cmake — what the build-time embedding scripts share (included by
# cmake/embed_assets.cmake and station/serve/embed_web.cmake, both run with -P).

# ${out_var} = the bytes of `file` as C initialiser text "0x..,0x..," (16 per line,
# readable in a diff tool); ${out_var}_SIZE = how many bytes.
function(ats_bytes_of file out_var)
  if(NOT EXISTS "${file}")
    message(FATAL_ERROR "${file} is missing")
  endif()
  file(READ "${file}" hex HEX)
  string(LENGTH "${hex}" hex_len)
  math(EXPR size "${hex_len} / 2")
  string(REGEX REPLACE "([0-9a-f][0-9a-f])" "0x\\1," bytes "${hex}")
  string(REGEX REPLACE "((0x..,){16})" "\\1\n" bytes "${bytes}")
  set(${out_var} "${bytes}" PARENT_SCOPE)
  set(${out_var}_SIZE "${size}" PARENT_SCOPE)
endfunction()

# Write `text` to `path` only when it differs from what is there, so an unchanged
# input does not recompile the library built from the generated file.
function(ats_write_if_changed path text)
  if(EXISTS "${path}")
    file(READ "${path}" old)
    if(old STREQUAL text)
      return()
    endif()
  endif()
  file(WRITE "${path}" "${text}")
endfunction()
