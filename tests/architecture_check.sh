#!/usr/bin/env bash
# Keeps the architecture of the README visible in the tree: lib/ includes no Qt, GL or gphoto2
# header, and every module includes only the modules below it.
set -u
root="$(cd "$(dirname "$0")/.." && pwd)"
status=0

if grep -rnE '#include *[<"](Q[A-Za-z]|GL/|epoxy/|EGL/|gphoto2)' "$root/lib"; then
    echo "lib/ must not include Qt, GL or gphoto2 headers (the lines above)"
    status=1
fi

declare -A allowed=(
    [base]=""
    [model]="base"
    [io]="base model"
    [raster]="base model"
    [relief]="base model"
    [calib]="base model"
    [align]="base model raster"
    [samples]="base model io raster"
    [fit]="base model io raster samples"
    [render]="base model io raster samples fit"
    [synth]="base model io raster samples calib"
    [pipeline]="base model io raster samples fit render relief synth calib align"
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
