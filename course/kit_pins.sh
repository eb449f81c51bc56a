#!/bin/bash
# Check the student kit's pins (course/student/requirements.txt) for each Python version and platform its README
# promises, without installing anything: bash course/kit_pins.sh [python]. For each, pip resolves
#   resolve: the notebooks' needs (requirements.in) within the pins (the pins are consistent there);
#   wheels:  every pin alone (--no-deps), as the kit installs them (each has a wheel there);
# pip judges environment markers by this machine, so the lines for one platform only are tried there apart.
set -u
PY=${1:-python3}
KIT=$(dirname "$0")/student
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
declare -A PLATFORMS=(
    [manylinux_x86_64]="--platform manylinux_2_28_x86_64 --platform manylinux2014_x86_64 --platform manylinux1_x86_64"
    [macos_arm64]="--platform macosx_14_0_arm64"
    [win_amd64]="--platform win_amd64")
declare -A ONLY=([manylinux_x86_64]="" [macos_arm64]="appnope==1.0.0" [win_amd64]="colorama==0.4.6 pywinpty==3.1.2")
status=0
for version in 3.11 3.12 3.13; do
    for platform in manylinux_x86_64 macos_arm64 win_amd64; do
        dry=("$PY" -m pip install --disable-pip-version-check --quiet --dry-run --ignore-installed --target "$TMP/t"
             --only-binary :all: --python-version "$version" ${PLATFORMS[$platform]})
        result="$version $platform:"
        "${dry[@]}" -r "$KIT/requirements.in" -c "$KIT/requirements.txt" >"$TMP/log" 2>&1 && result+=" resolve ok" ||
            { result+=" resolve FAILED ($(grep ERROR "$TMP/log" | head -1))"; status=1; }
        "${dry[@]}" --no-deps -r "$KIT/requirements.txt" ${ONLY[$platform]} >"$TMP/log" 2>&1 && result+=", wheels ok" ||
            { result+=", wheels FAILED ($(grep ERROR "$TMP/log" | head -1))"; status=1; }
        echo "$result"
    done
done
exit $status
