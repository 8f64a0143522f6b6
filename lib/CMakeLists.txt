# One static library per module; dependencies point down (see docs/architecture.md "Architecture").
# The build's version from git, regenerated at every build (cmake/version.cmake); written only
# when it changes, so a new commit recompiles base/version.cpp alone.
add_custom_target(relume_version
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBINARY_DIR=${PROJECT_BINARY_DIR}
          -DBASE_VERSION=${PROJECT_VERSION} -P ${PROJECT_SOURCE_DIR}/cmake/version.cmake
  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/relume_version.inc ${PROJECT_BINARY_DIR}/packaging/version.cmake
             ${PROJECT_BINARY_DIR}/packaging/changelog.Debian.gz
  COMMENT "Version from git" VERBATIM)

relume_module(base
  SOURCES base/job.cpp base/log.cpp base/parallel.cpp base/version.cpp
  DEPS Threads::Threads)
target_include_directories(relume_base PRIVATE ${PROJECT_BINARY_DIR}/generated)
add_dependencies(relume_base relume_version)

relume_module(model
  SOURCES model/camera.cpp model/light.cpp model/mesh.cpp model/project.cpp model/reflectance.cpp
          model/sphere_outline.cpp model/color_correction.cpp model/learned_basis.cpp
  DEPS relume::base Eigen3::Eigen)

relume_module(io
  SOURCES io/atomic_file.cpp io/camera_json.cpp io/image_io.cpp io/lp_file.cpp io/mesh_io.cpp
          io/ply_export.cpp io/gltf_export.cpp io/project_file.cpp io/project_lock.cpp io/camera_formats.cpp
          io/camera_format_meshlab.cpp io/camera_format_colmap.cpp io/camera_format_metashape.cpp io/exif_focal.cpp io/point_pairs.cpp
          io/journal.cpp io/file_digest.cpp
  DEPS relume::model nlohmann_json::nlohmann_json opencv_core
  PRIVATE_DEPS OpenSSL::Crypto OpenMeshCore opencv_imgcodecs opencv_imgproc PkgConfig::LIBRAW PkgConfig::LIBEXIF
               PkgConfig::LIBXML2 TinyGLTF::TinyGLTF)

# GPU plumbing: contexts, GL objects, the embedded shaders. Knows no domain types.
file(GLOB RELUME_SHADER_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/shaders/*.comp ${PROJECT_SOURCE_DIR}/shaders/*.glsl
     ${PROJECT_SOURCE_DIR}/shaders/*.vert ${PROJECT_SOURCE_DIR}/shaders/*.frag)
set(RELUME_EMBEDDED_SHADERS ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
string(REPLACE ";" "|" RELUME_SHADER_LIST "${RELUME_SHADER_FILES}")  # a list survives the command line
add_custom_command(
  OUTPUT ${RELUME_EMBEDDED_SHADERS}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${RELUME_EMBEDDED_SHADERS} "-DSOURCES=${RELUME_SHADER_LIST}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  DEPENDS ${RELUME_SHADER_FILES} ${PROJECT_SOURCE_DIR}/cmake/embed_shaders.cmake
  COMMENT "Embedding shaders" VERBATIM)
relume_module(gpu
  SOURCES gpu/context.cpp gpu/egl_context.cpp gpu/gl_objects.cpp gpu/shaders.cpp gpu/chunk_plan.cpp ${RELUME_EMBEDDED_SHADERS}
  DEPS relume::base
  PRIVATE_DEPS PkgConfig::EPOXY)

relume_module(raster
  SOURCES raster/rasterizer.cpp raster/views.cpp raster/surface_hit.cpp raster/gpu_rasterizer.cpp raster/id_raster.cpp
  DEPS relume::model relume::gpu opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_calib3d)

# Image-to-geometry alignment: camera from point pairs (PnP), mutual-information refinement.
relume_module(align
  SOURCES align/reprojection.cpp align/pnp.cpp align/occlusion.cpp align/geometric_render.cpp align/photo_texture.cpp
          align/mutual_information.cpp align/mi_refine.cpp align/overlay.cpp
  DEPS relume::raster opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_calib3d)

relume_module(samples
  SOURCES samples/sample_store.cpp samples/moments.cpp samples/projection.cpp samples/sample_cache.cpp
          samples/gpu_moments.cpp samples/gpu_projection.cpp samples/normal_equations.cpp samples/propagation.cpp
          samples/basis_learning.cpp samples/gpu_chunk.cpp samples/gpu_normal_equations.cpp
  DEPS relume::raster relume::io relume::gpu opencv_core
  PRIVATE_DEPS ZLIB::ZLIB)

relume_module(calib
  SOURCES calib/sphere_outline.cpp calib/outline_pixels.cpp calib/conic_fit.cpp calib/rim_search.cpp
          calib/highlight.cpp calib/sphere_light.cpp
          calib/color_science.cpp calib/color_chart.cpp calib/chart_detection.cpp calib/color_fit.cpp
  DEPS relume::model opencv_core
  PRIVATE_DEPS opencv_imgproc opencv_calib3d opencv_mcc)

relume_module(fit
  SOURCES fit/fitter.cpp fit/basis_fitter.cpp fit/coverage.cpp fit/gpu_fitter.cpp fit/gpu_basis_fitter.cpp
  DEPS relume::samples relume::gpu
  PRIVATE_DEPS PkgConfig::EPOXY)

# The next light: votes over the largest angular gaps, scored by simulated shadow maps.
relume_module(suggest
  SOURCES suggest/next_light.cpp suggest/gpu_scoring.cpp suggest/coverage_measure.cpp
  DEPS relume::samples relume::raster relume::gpu)

relume_module(render
  SOURCES render/relight_renderer.cpp render/gpu_relight_renderer.cpp render/error_map.cpp render/coverage_image.cpp
  DEPS relume::fit relume::raster relume::gpu opencv_core
  PRIVATE_DEPS opencv_imgproc)

relume_module(relief
  SOURCES relief/photometric_stereo.cpp relief/normal_integration.cpp relief/relief_mesh.cpp
  DEPS relume::model opencv_core
  PRIVATE_DEPS opencv_imgproc)

relume_module(synth
  SOURCES synth/shapes.cpp synth/materials.cpp synth/photo_renderer.cpp synth/acquisition.cpp
          synth/color_chart_scene.cpp
  DEPS relume::raster relume::io relume::model relume::calib opencv_core
  PRIVATE_DEPS opencv_imgproc)

# Tethered capture: cameras through libgphoto2 on one camera thread, downloads staged into the
# project, a watch folder, and each shot's way through the pipeline (docs/capture.md).
relume_module(capture
  SOURCES capture/camera.cpp capture/gphoto_camera.cpp capture/staging.cpp capture/tether.cpp
          capture/camera_thread.cpp capture/watch_folder.cpp
  DEPS relume::io
  PRIVATE_DEPS PkgConfig::GPHOTO2)

relume_module(pipeline
  SOURCES pipeline/session.cpp pipeline/session_lights.cpp pipeline/session_align.cpp pipeline/light_detection.cpp
          pipeline/validation.cpp pipeline/rti_import.cpp pipeline/model_export.cpp pipeline/alignment.cpp pipeline/view_setup.cpp pipeline/project_repair.cpp
          pipeline/project_check.cpp
          pipeline/color_calibration.cpp pipeline/session_color.cpp pipeline/compute_device.cpp pipeline/session_suggest.cpp
          pipeline/model_selection.cpp pipeline/events.cpp pipeline/snapshots.cpp pipeline/session_commit.cpp
          pipeline/session_edit.cpp pipeline/session_capture.cpp pipeline/shot_processor.cpp pipeline/capture_run.cpp
          pipeline/gpu_model.cpp pipeline/compute_engine.cpp
          pipeline/commands.cpp
  DEPS relume::render relume::suggest relume::fit relume::samples relume::calib relume::align relume::relief relume::io
       relume::capture)

# What `relume bench`, `relume demo` and the tests need and the product does not: experiments,
# protocols, plots, the demo, dataset readers, synthetic scenes. Only app/cli and tests link it.
relume_module(lab
  SOURCES lab/align_experiments.cpp lab/experiments.cpp lab/guide_experiment.cpp lab/light_experiments.cpp
          lab/rti_protocol.cpp lab/demo.cpp
  DEPS relume::pipeline relume::synth)
