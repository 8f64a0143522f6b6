#!/usr/bin/env bash
# Keeps the architecture (docs/architecture.md) visible in the tree: lib/ includes no Qt, GL or
# gphoto2 header, every module includes only the modules below it, the product library links
# no lab (experiments, synthetic scenes), and no binary carries a path of the build machine.
set -u
root="$(cd "$(dirname "$0")/.." && pwd)"
status=0

if grep -rnE '#include *[<"]Q[A-Za-z]' "$root/lib"; then
    echo "lib/ must not include Qt headers (the lines above)"
    status=1
fi
# gphoto2 only in the capture module, behind its Camera interface.
if grep -rnE '#include *[<"]gphoto2' "$root/lib" "$root/app" | grep -vE '^[^:]*/lib/capture/[a-z_]+\.cpp:'; then
    echo "gphoto2 headers belong in lib/capture/*.cpp only (the lines above)"
    status=1
fi
# GL only where GPU work lives: the gpu module and the gpu_*.cpp twins of other modules; no
# header outside lib/gpu/*.cpp names GL.
if grep -rnE '#include *[<"](GL/|epoxy/|EGL/)' "$root/lib" --include='*.h' --include='*.cpp' |
        grep -vE '^[^:]*/lib/gpu/[a-z_]+\.cpp:|^[^:]*/lib/[a-z]+/gpu_[a-z_]+\.cpp:'; then
    echo "GL headers belong in lib/gpu/*.cpp and lib/<module>/gpu_*.cpp only (the lines above)"
    status=1
fi

declare -A allowed=(
    [base]=""
    [model]="base"
    [io]="base model"
    [raster]="base model gpu"
    [relief]="base model"
    [calib]="base model"
    [align]="base model raster"
    [samples]="base model io raster gpu"
    [gpu]="base"
    [fit]="base model io raster samples gpu"
    [suggest]="base model io raster samples gpu"
    [render]="base model io raster samples fit gpu"
    [synth]="base model io raster samples calib gpu"
    [capture]="base model io"
    [pipeline]="base model io raster samples fit render relief calib align gpu suggest capture"
    [lab]="base model io raster samples fit render relief synth calib align gpu suggest capture pipeline"
)
for module in "${!allowed[@]}"; do
    for used in $(grep -rhoE '#include "[a-z_]+/' "$root/lib/$module" | sed -E 's/#include "([a-z_]+)\//\1/' | sort -u); do
        [ "$used" = "$module" ] && continue
        if [[ " ${allowed[$module]} " != *" $used "* ]]; then
            echo "lib/$module includes lib/$used, which is not below it:"
            grep -rn "#include \"$used/" "$root/lib/$module"
            status=1
        fi
    done
done
# Every module folder has its row above (a new module must say what it may use).
for dir in "$root"/lib/*/; do
    module="$(basename "$dir")"
    if [ -z "${allowed[$module]+set}" ]; then
        echo "lib/$module has no row in this check's table of allowed dependencies"
        status=1
    fi
done
# The product (pipeline and below) never links the lab or the synthetic scenes.
if grep -nE 'relume_module\(pipeline' -A8 "$root/lib/CMakeLists.txt" | grep -E 'relume::(lab|synth)'; then
    echo "relume_pipeline links the lab or synth (the line above): only app/cli and tests may"
    status=1
fi
# Data is found at run time ($RELUME_DATA, the install prefix), never through a path baked in.
if grep -rn 'PROJECT_SOURCE_DIR}/\.\./shared' "$root/app" "$root/lib" --include=CMakeLists.txt; then
    echo "a build-time path to the shared data is compiled in (the line above): find it at run time"
    status=1
fi
# The studio is a client of the engine, like the CLI: it reaches the pipeline (sessions, commands,
# events, snapshots) and the plain types below it, the renderer its viewport draws with and the
# GPU context it wraps; never the stages themselves (fitting, sampling, calibration ...). Its
# benchmark may build synthetic scenes.
for used in $(grep -rhoE '#include "[a-z_]+/' "$root/app/studio" --exclude-dir=bench | sed -E 's/#include "([a-z_]+)\//\1/' | sort -u); do
    case " base model io gpu render pipeline capture viewport panels " in
        *" $used "*) ;;
        *) echo "app/studio includes lib/$used: the studio reaches the engine through lib/pipeline only:"
           grep -rn "#include \"$used/" "$root/app/studio" --exclude-dir=bench
           status=1 ;;
    esac
done
# Widgets hold no pipeline logic: no panel or the viewport calls a Session (the Engine does).
if grep -rnE 'pipeline::Session\b|Session::' "$root/app/studio/panels" "$root/app/studio/viewport"; then
    echo "a widget calls the Session (the lines above): widgets ask the Engine (app/studio/engine.h)"
    status=1
fi
[ $status -eq 0 ] && echo "architecture: ok"
exit $status
