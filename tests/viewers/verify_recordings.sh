#!/bin/sh
# Checks taskgram's recordings with the viewers' own tools, non-interactively:
# rerun's CLI verifies and lists the .rrd, checks the .mcap and imports it the
# way the rerun viewer does (Foxglove protobuf channels must come out as
# rerun archetypes, not raw blobs), and tests/viewers/decode_mcap.py decodes
# every MCAP message from the file's own schemas, as Foxglove does.
#
#   python3 -m venv /tmp/rrvenv
#   /tmp/rrvenv/bin/pip install rerun-sdk==0.36.3 mcap==1.6.0 mcap-protobuf-support==0.6.0
#   PATH=/tmp/rrvenv/bin:$PATH tests/viewers/verify_recordings.sh [target/release/taskgram]
#
# Run from the repository's root. Exit 0 when every check passes.
set -eu
taskgram=${1:-target/release/taskgram}
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
failed=0
fail() { echo "FAIL: $*" >&2; failed=1; }

# A listing of an .rrd (`rerun rrd print`) has a chunk of ENTITY with COMPONENT.
has() {
    grep -q -E -- "- $2 - data columns: \[(.* )?($2@)?$3[] ]" "$1" || fail "$(basename "$1"): no $3 on $2"
}

"$taskgram" run scenarios/paper-fig1/nominal.toml --mcap "$out/run.mcap" --rrd "$out/run.rrd" >/dev/null
"$taskgram" run scenarios/paper-fig1/q-push.toml --log-every 1 \
    --mcap "$out/fail.mcap" --rrd "$out/fail.rrd" >/dev/null
# A remove fault: the wall leaves the world at t = 0.
"$taskgram" run scenarios/paper-fig1/r-no-wall.toml \
    --mcap "$out/removed.mcap" --rrd "$out/removed.rrd" >/dev/null

echo "== rerun rrd verify"
rerun rrd verify "$out/run.rrd" "$out/fail.rrd" "$out/removed.rrd" || fail "rerun rrd verify"

echo "== rerun rrd print: the entities the README promises"
rerun rrd print "$out/run.rrd" >"$out/run.txt" 2>&1 || fail "rerun rrd print"
has "$out/run.txt" /world ViewCoordinates:xyz
has "$out/run.txt" /world/links/base_link Transform3D:translation
has "$out/run.txt" /world/links/base_link/shape_0 Cylinders3D:radii
has "$out/run.txt" /world/objects/table/shape_0 Boxes3D:half_sizes
has "$out/run.txt" /world/tool Transform3D:quaternion
has "$out/run.txt" /world/tool_path/0 LineStrips3D:strips
has "$out/run.txt" /world/wrist_force Arrows3D:vectors
has "$out/run.txt" /plots/force/z Scalars:scalars
has "$out/run.txt" /plots/margin/G_R Scalars:scalars
has "$out/run.txt" /events TextLog:level
has "$out/run.txt" /active_task StateChange:state
has "$out/run.txt" /run/program TextDocument:text
has "$out/run.txt" /program_graph GraphNodes:node_ids
has "$out/run.txt" /program_graph GraphEdges:edges
has "$out/run.txt" /program_graph/active GraphNodes:node_ids
grep -q "/viewport - data columns" "$out/run.txt" || fail "no blueprint viewport"
rerun rrd print "$out/removed.rrd" >"$out/removed.txt" 2>&1 || fail "rerun rrd print"
has "$out/removed.txt" /world/tool Transform3D:translation
has "$out/removed.txt" /world/objects/wall Clear:is_recursive

echo "== rerun mcap check"
rerun mcap check "$out/run.mcap" || fail "rerun mcap check"
rerun mcap check "$out/removed.mcap" >/dev/null || fail "rerun mcap check (removed)"

echo "== rerun mcap convert: what rerun's importer makes of the MCAP"
rerun mcap convert "$out/run.mcap" -o "$out/from-mcap.rrd" 2>/dev/null || fail "rerun mcap convert"
rerun rrd verify "$out/from-mcap.rrd" || fail "rerun rrd verify (converted)"
rerun rrd print "$out/from-mcap.rrd" >"$out/from-mcap.txt" 2>&1
has "$out/from-mcap.txt" /tf Transform3D:child_frame
has "$out/from-mcap.txt" /log TextLog:text
# Not a Foxglove well-known type for rerun: decoded from the schema into a struct.
has "$out/from-mcap.txt" /taskgram/wrench taskgram.Wrench:message
has "$out/from-mcap.txt" /scene foxglove.SceneUpdate:message
if grep -q "McapMessage:data" "$out/from-mcap.txt"; then
    fail "rerun's importer fell back to raw blobs for some channel"
fi
rerun mcap convert "$out/removed.mcap" -o "$out/removed-from-mcap.rrd" 2>/dev/null || fail "rerun mcap convert (removed)"
rerun rrd verify "$out/removed-from-mcap.rrd" || fail "rerun rrd verify (converted, removed)"

echo "== every MCAP message decoded from its own schema (as Foxglove does)"
python3 tests/viewers/decode_mcap.py "$out/run.mcap" || fail "decode_mcap.py run.mcap"
python3 tests/viewers/decode_mcap.py "$out/fail.mcap" >/dev/null || fail "decode_mcap.py fail.mcap"
python3 tests/viewers/decode_mcap.py "$out/removed.mcap" >/dev/null || fail "decode_mcap.py removed.mcap"

[ "$failed" = 0 ] && echo "all checks passed"
exit "$failed"
