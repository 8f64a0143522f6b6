# What `cmake --install` puts under the prefix, and the two Debian packages CPack makes of it
# (scripts/package; docs/packaging.md):
#   relume         the command line: bin/relume, its man pages, the demo's sample data
#   relume-studio  the desktop application: bin/relume-studio, its desktop entry, icons, AppStream
# The build tree has the installed layout too (bin/, share/relume/data), so that a binary finds its
# data the same way built and installed: <its folder>/../share/relume/data, never a build-time path.
include(GNUInstallDirs)

set(RELUME_PACKAGING_DIR ${CMAKE_CURRENT_LIST_DIR})
set(RELUME_GENERATED_PACKAGING ${PROJECT_BINARY_DIR}/packaging)

# The sample data beside the build tree's binaries, as installed.
add_custom_target(relume_sample_data ALL
  COMMAND ${CMAKE_COMMAND} -E copy_directory ${PROJECT_SOURCE_DIR}/data ${PROJECT_BINARY_DIR}/share/relume/data
  COMMENT "Sample data into the build tree" VERBATIM)

install(DIRECTORY ${PROJECT_SOURCE_DIR}/data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/relume/data COMPONENT cli)
foreach(pkg relume relume-studio)
  set(component cli)
  if(pkg STREQUAL "relume-studio")
    set(component studio)
  endif()
  install(FILES ${RELUME_PACKAGING_DIR}/copyright ${RELUME_GENERATED_PACKAGING}/changelog.Debian.gz
          DESTINATION ${CMAKE_INSTALL_DATADIR}/doc/${pkg} COMPONENT ${component})
endforeach()

# Man pages from the binaries' --help (help2man), after both are built.
find_program(RELUME_HELP2MAN help2man REQUIRED)  # Debian package help2man (scripts/setup.sh)
set(RELUME_MAN_DIR ${PROJECT_BINARY_DIR}/man)
if(RELUME_BUILD_STUDIO)
  add_custom_command(OUTPUT ${RELUME_MAN_DIR}/relume.1.gz
    COMMAND ${RELUME_PACKAGING_DIR}/man-pages $<TARGET_FILE:relume> $<TARGET_FILE:relume-studio> ${RELUME_MAN_DIR}
    DEPENDS relume relume-studio ${RELUME_PACKAGING_DIR}/man-pages
    COMMENT "Man pages" VERBATIM)
  add_custom_target(relume_man_pages ALL DEPENDS ${RELUME_MAN_DIR}/relume.1.gz)
  install(DIRECTORY ${RELUME_MAN_DIR}/ DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT cli
          FILES_MATCHING PATTERN "relume.1.gz" PATTERN "relume-*.1.gz" PATTERN "relume-studio.1.gz" EXCLUDE)
  install(FILES ${RELUME_MAN_DIR}/relume-studio.1.gz DESTINATION ${CMAKE_INSTALL_MANDIR}/man1 COMPONENT studio)

  # The studio's desktop entry, AppStream metadata and icons (hicolor sizes from the SVG, rsvg-convert).
  install(FILES ${RELUME_PACKAGING_DIR}/org.relume.Relume.desktop DESTINATION ${CMAKE_INSTALL_DATADIR}/applications
          COMPONENT studio)
  install(FILES ${RELUME_PACKAGING_DIR}/org.relume.Relume.metainfo.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/metainfo
          COMPONENT studio)
  set(icon_svg ${RELUME_PACKAGING_DIR}/icons/org.relume.Relume.svg)
  install(FILES ${icon_svg} DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/scalable/apps COMPONENT studio)
  find_program(RELUME_RSVG_CONVERT rsvg-convert REQUIRED)  # Debian package librsvg2-bin (scripts/setup.sh)
  set(icon_pngs)
  foreach(size 16 22 24 32 48 64 128 256 512)
    set(png ${PROJECT_BINARY_DIR}/icons/${size}x${size}/org.relume.Relume.png)
    add_custom_command(OUTPUT ${png}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${PROJECT_BINARY_DIR}/icons/${size}x${size}
      COMMAND ${RELUME_RSVG_CONVERT} -w ${size} -h ${size} ${icon_svg} -o ${png}
      DEPENDS ${icon_svg} VERBATIM)
    list(APPEND icon_pngs ${png})
    install(FILES ${png} DESTINATION ${CMAKE_INSTALL_DATADIR}/icons/hicolor/${size}x${size}/apps COMPONENT studio)
  endforeach()
  add_custom_target(relume_icons ALL DEPENDS ${icon_pngs})
endif()

# The Debian packages (CPack DEB, one per component; docs/packaging.md). A description is its
# synopsis line, then the long description: CPack indents it, and an empty line separates paragraphs.
set(CPACK_GENERATOR "DEB")
set(CPACK_PACKAGE_NAME "relume")
set(CPACK_PACKAGE_VENDOR "Relume developers")
set(CPACK_PACKAGE_CONTACT "Relume developers <developers@relume.org>")
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})  # replaced by the version from git (CPACK_PROJECT_CONFIG_FILE)
set(CPACK_PROJECT_CONFIG_FILE ${RELUME_GENERATED_PACKAGING}/version.cmake)
set(CPACK_PACKAGING_INSTALL_PREFIX "/usr")
set(CPACK_STRIP_FILES ON)
set(CPACK_DEB_COMPONENT_INSTALL ON)
set(CPACK_COMPONENTS_ALL cli studio)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_RELEASE 1)
set(CPACK_DEBIAN_PACKAGE_SOURCE "relume")
set(CPACK_DEBIAN_PACKAGE_MAINTAINER "Relume developers <developers@relume.org>")
set(CPACK_DEBIAN_PACKAGE_PRIORITY "optional")
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_ENABLE_COMPONENT_DEPENDS ON)
set(CPACK_DEBIAN_COMPRESSION_TYPE "xz")

set(CPACK_DEBIAN_CLI_PACKAGE_NAME "relume")
set(CPACK_DEBIAN_CLI_PACKAGE_SECTION "graphics")
# libepoxy opens libEGL at run time (shlibdeps cannot see it): the GPU path; without it, the CPU.
set(CPACK_DEBIAN_CLI_PACKAGE_RECOMMENDS "libegl1, libgl1-mesa-dri")
set(CPACK_COMPONENT_CLI_DESCRIPTION
"relightable per-vertex reflectance from photos under a moving light
Relume turns photos of an object lit by a hand-held lamp into a relightable,
per-vertex reflectance model on the object's 3D scan: each photo's light from
a chrome sphere, cameras aligned to the mesh, colours from a ColorChecker
chart, a fit after every photo, guidance on where to put the lamp next,
validation against control photos, and export as PLY and glTF.

This package has the command-line tool relume, its manual pages and the
demo's sample object; the desktop application is in relume-studio.")

set(CPACK_DEBIAN_STUDIO_PACKAGE_NAME "relume-studio")
set(CPACK_DEBIAN_STUDIO_PACKAGE_SECTION "graphics")
set(CPACK_COMPONENT_STUDIO_DEPENDS cli)
set(CPACK_COMPONENT_STUDIO_DESCRIPTION
"desktop application of Relume: capture, fit and check a relightable model
Relume Studio is the desktop application of Relume. Photos arrive from the
tethered camera (libgphoto2) or a folder; after each one the model is fitted
again and drawn, relit by the light dial, and the next lamp positions are
shown. It opens the same project folders as the relume command line.")

include(CPack)
