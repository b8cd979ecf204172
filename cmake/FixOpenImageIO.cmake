# Debian 12's OpenImageIOConfig.cmake lists /usr/include/opencv4 among the interface include
# directories of OpenImageIO::OpenImageIO although OIIO's public headers do not need OpenCV;
# CMake refuses to generate with a missing path. Drop the paths that do not exist instead of
# pulling in libopencv-dev. (Its imported tool targets also need the openimageio-tools package,
# which cmake/setup.sh installs.)
if(TARGET OpenImageIO::OpenImageIO)
  get_target_property(_oiio_inc OpenImageIO::OpenImageIO INTERFACE_INCLUDE_DIRECTORIES)
  if(_oiio_inc)
    set(_oiio_keep "")
    foreach(_dir IN LISTS _oiio_inc)
      if(EXISTS "${_dir}" OR _dir MATCHES "^\\$<")
        list(APPEND _oiio_keep "${_dir}")
      endif()
    endforeach()
    set_target_properties(OpenImageIO::OpenImageIO PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_oiio_keep}")
  endif()
endif()
