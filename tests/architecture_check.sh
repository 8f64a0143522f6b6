#!/usr/bin/env bash
# Keeps the architecture of the README visible in the tree: lib/ includes no Qt, GL or gphoto2
# header, and every module includes only the modules below it.
set -u
root="$(cd "$(dirname "$0")/.." && pwd)"
status=0

if grep -rnE '#include *[<"](Q[A-Za-z]|gphoto2)' "$root/lib"; then
    echo "lib/ must not include Qt or gphoto2 headers (the lines above)"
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
    [pipeline]="base model io raster samples fit render relief synth calib align gpu suggest"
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
[ $status -eq 0 ] && echo "architecture: ok"
exit $status
