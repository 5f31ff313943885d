#!/usr/bin/env bash
# The catalogue of bad input (docs/scenarios.md, "Bad input"): malformed scenario files, --set
# overrides, sweeps, NIfTI volume and label files and command lines. Each case must exit with 2,
# print nothing on stdout and exactly one non-empty line on stderr holding the expected fragments
# (the file, the key path or byte offset, the rule), and a `div2a run ... --out DIR` must leave
# neither DIR nor a DIR.part-* staging directory. A sweep with one invalid point is checked for
# its own behaviour instead: that row fails with the error, the others succeed, exit status 1.
# Usage: cli_bad_input_catalogue.sh DIV2A_BINARY SOURCE_DIR
set -u
bin=$1
src=$2
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"  # a run without --out writes to ./div2a-out/<scenario name>
cases=0
fail=0
ok() { echo "ok: $*"; }
bad_case() { echo "FAIL: $*"; fail=1; }

# bad NAME FRAGMENT... -- DIV2A_ARGS...
bad() {
  local name=$1 frags=() a prev="" out="" why="" rc n line existed
  shift
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do frags+=("$1"); shift; done
  shift
  for a in "$@"; do
    [ "$prev" = "--out" ] && out=$a
    prev=$a
  done
  cases=$((cases + 1))
  existed=no
  [ -n "$out" ] && [ -e "$out" ] && existed=yes  # then only no staging directory may be left
  timeout 20 "$bin" "$@" > "$dir/stdout" 2> "$dir/stderr"
  rc=$?
  n=$(grep -c '' "$dir/stderr")
  line=$(head -n 1 "$dir/stderr")
  [ "$rc" -eq 2 ] || why+="; exit $rc, expected 2"
  [ "$n" -eq 1 ] && [ -n "$line" ] && [ -z "$(tail -c 1 "$dir/stderr")" ] || why+="; $n lines on stderr"
  [ -s "$dir/stdout" ] && why+="; stdout not empty: $(head -c 200 "$dir/stdout")"
  for a in "${frags[@]}"; do
    [[ "$line" == *"$a"* ]] || why+="; no '$a' in the line"
  done
  if [ -n "$out" ]; then
    [ "$existed" = no ] && [ -e "$out" ] && why+="; $out was left behind"
    compgen -G "$out.part-*" > /dev/null && why+="; a staging directory $out.part-* was left behind"
  fi
  if [ -n "$why" ]; then
    bad_case "$name${why}: stderr: $(head -c 600 "$dir/stderr")"
  else
    ok "$name -> $line"
  fi
}

# scen NAME JSON FRAGMENT... [-- MORE_ARGS...]: the scenario text in NAME.json, run as
# `div2a run FILE MORE_ARGS --out DIR`; the line must also name the file.
scen() {
  local name=$1 json=$2 frags=()
  shift 2
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do frags+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  local f="$dir/$name.json"
  printf '%s' "$json" > "$f"
  bad "scenario $name" "$f: " "${frags[@]}" -- run "$f" "$@" --out "$dir/out-$name"
}

# ---------------------------------------------------------------------------------------------
# Scenario files: unknown keys, wrong types, out-of-range and inconsistent values.
scen unknown_top_key '{"mashine": {"p": 4}}' "mashine: unknown key; allowed here: bus, checks, dsp, faults"
scen unknown_machine_key '{"machine": {"p": 4, "colour": 1}}' "machine.colour: unknown key; allowed here: ilv, p, reuse_loading"
scen unknown_trace_key '{"trace": {"event": true}}' "trace.event: unknown key; allowed here:" "events"
scen unknown_vp_key '{"voxel_processor": {"clock_ns": 25}}' "voxel_processor.clock_ns: unknown key; allowed here:"
scen section_not_object '{"volume": [64]}' "volume: must be an object (got [64])"
scen name_not_string '{"name": 5}' "name_not_string.json: name: must be a string (got 5)"
scen purpose_not_string '{"purpose": ["a", "b"]}' 'purpose_not_string.json: purpose: must be a string (got ["a","b"])'
scen p_string '{"machine": {"p": "16"}}' 'machine.p: must be an integer from 1 to 128 (got "16")'
scen p_fraction '{"machine": {"p": 4.5}}' "machine.p: must be an integer from 1 to 128 (got 4.5)"
scen perspective_number '{"view": {"perspective": 1}}' "view.perspective: must be true or false (got 1)"
scen latency_string '{"link": {"latency_ns": "fast"}}' 'link.latency_ns: must be a number from 0 to 1e+09 (got "fast")'
scen r3_unknown '{"voxel_processor": {"r3": "outside"}}' 'voxel_processor.r3: must be one of external, inside (got "outside")'
scen corner_number '{"voxel_processor": {"corner": 1}}' "voxel_processor.corner: must be one of max, typical, min (got 1)"
scen evaluation_unknown '{"voxel_processor": {"evaluation": "exact"}}' 'voxel_processor.evaluation: must be one of fast, per_cycle, loosely_timed (got "exact")'
scen evaluation_number '{"voxel_processor": {"evaluation": 2}}' "voxel_processor.evaluation: must be one of fast, per_cycle, loosely_timed (got 2)"
# The loosely-timed level has no stages, banks or controllers: what needs them is refused by its key.
lt_why="is not available with voxel_processor.evaluation loosely_timed (no stages, banks or controllers there; use fast)"
scen lt_vcd '{"voxel_processor": {"evaluation": "loosely_timed"}, "trace": {"vcd": true}}' "trace.vcd: $lt_why"
scen lt_lockstep '{"voxel_processor": {"evaluation": "loosely_timed"}, "checks": {"lockstep": true}}' "checks.lockstep: $lt_why"
scen lt_memory_check '{"voxel_processor": {"evaluation": "loosely_timed"}, "checks": {"memory": true}}' "checks.memory: $lt_why"
scen lt_bit_flip '{"voxel_processor": {"evaluation": "loosely_timed"}, "faults": {"sram_bit_flip": {"voxel": [1, 2, 3]}}}' "faults.sram_bit_flip: $lt_why"
scen lt_upset '{"voxel_processor": {"evaluation": "loosely_timed"}, "faults": {"controller_upset": {}}}' "faults.controller_upset: $lt_why"
scen lt_stuck_fifo '{"voxel_processor": {"evaluation": "loosely_timed"}, "faults": {"stuck_result_fifo": {}}}' "faults.stuck_result_fifo: $lt_why"
# The waveforms' disk, bounded before the run from the window and the signals (not after 1.5 GB).
scen waveform_bytes '{"machine": {"p": 4}, "trace": {"vcd": true, "vcd_cycles": 10000000}}' \
  "trace.max_waveform_bytes: the waveforms asked for (4 processors x 10000000 cycles) may take up to " "GB, more than the bound of 1 GB"
scen waveform_bytes_low '{"trace": {"vcd": true, "max_waveform_bytes": 100}}' "trace.max_waveform_bytes: must be from 10000 to 10000000000000 (got 100)"
scen arbitration '{"bus": {"arbitration": "lottery"}}' "bus.arbitration: must be one of fcfs, round-robin, fixed-priority"
scen kind_unknown '{"volume": {"kind": "cube"}}' "volume.kind: must be one of head, sphere, marschner-lobb, smooth, random, nifti"
scen p_too_big '{"machine": {"p": 256}}' "machine.p: must be from 1 to 128 (got 256)"
scen threshold_range '{"render": {"threshold": 5000}}' "render.threshold: must be from 0 to 4095 (got 5000)"
scen step_zero '{"view": {"step": 0}}' "view.step: must be from 0.015625 to 4 (got 0)"
scen seed_negative '{"volume": {"seed": -1}}' "volume.seed: must be from 0 to 2147483647 (got -1)"
# The DSP software's keys (dsp.*), at both ends of their ranges.
scen dsp_speed_low '{"dsp": {"speed_factor": 0.001}}' "dsp.speed_factor: must be from 0.01 to 1000 (got 0.001)"
scen dsp_speed_high '{"dsp": {"speed_factor": 1001}}' "dsp.speed_factor: must be from 0.01 to 1000 (got 1001)"
scen dsp_in_flight_low '{"dsp": {"rays_in_flight": 0}}' "dsp.rays_in_flight: must be from 1 to 64 (got 0)"
scen dsp_in_flight_high '{"dsp": {"rays_in_flight": 65}}' "dsp.rays_in_flight: must be from 1 to 64 (got 65)"
scen dsp_in_flight_fraction '{"dsp": {"rays_in_flight": 2.5}}' "dsp.rays_in_flight: must be an integer from 1 to 64 (got 2.5)"
scen dsp_reading '{"dsp": {"result_reading": "telepathy"}}' "dsp.result_reading: must be one of polling, interrupt, dma"
scen dsp_interrupt_low '{"dsp": {"interrupt_cycles": -1}}' "dsp.interrupt_cycles: must be from 0 to 1000000 (got -1)"
scen dsp_interrupt_high '{"dsp": {"interrupt_cycles": 1000001}}' "dsp.interrupt_cycles: must be from 0 to 1000000 (got 1000001)"
scen dsp_dma_low '{"dsp": {"dma_record_cycles": -1}}' "dsp.dma_record_cycles: must be from 0 to 1000000 (got -1)"
scen dsp_dma_high '{"dsp": {"dma_record_cycles": 1000001}}' "dsp.dma_record_cycles: must be from 0 to 1000000 (got 1000001)"
# The frame sequence (sequence.*).
scen sequence_frames_low '{"sequence": {"frames": 0}}' "sequence.frames: must be from 1 to 360 (got 0)"
scen sequence_frames_high '{"sequence": {"frames": 361}}' "sequence.frames: must be from 1 to 360 (got 361)"
scen sequence_azimuth_low '{"sequence": {"azimuth_step_deg": -361}}' "sequence.azimuth_step_deg: must be from -360 to 360 (got -361)"
scen sequence_azimuth_high '{"sequence": {"azimuth_step_deg": 361}}' "sequence.azimuth_step_deg: must be from -360 to 360 (got 361)"
scen sequence_elevation_low '{"sequence": {"elevation_step_deg": -181}}' "sequence.elevation_step_deg: must be from -180 to 180 (got -181)"
scen sequence_elevation_high '{"sequence": {"elevation_step_deg": 181}}' "sequence.elevation_step_deg: must be from -180 to 180 (got 181)"
scen sequence_elevation_leaves '{"sequence": {"frames": 3, "elevation_step_deg": 40}}' \
  "sequence.elevation_step_deg: must keep the last frame's elevation from -90 to 90 (it reaches 100)"
scen sequence_unknown '{"sequence": {"frame": 3}}' "sequence.frame: unknown key; allowed here: azimuth_step_deg, elevation_step_deg, frames"
scen sequence_with_fault '{"sequence": {"frames": 2}, "faults": {"misroute": {"processor": 1}}}' \
  "sequence.frames: must be 1 with a fault injected"
bad "validate a sequence with a fault" "$dir/sequence_with_fault.json: sequence.frames: must be 1 with a fault injected" \
  -- validate "$dir/sequence_with_fault.json"
scen link_too_fast '{"link": {"bytes_per_second": 1e13}}' "link.bytes_per_second: must be from 1000 to 1e+12"
scen pixels_zero '{"view": {"pixels": 0}}' "view.pixels: must be from 1 to 4096 (got 0)"
scen p_not_power '{"machine": {"p": 12}}' "machine.p: must be a power of two from 1 to 128 (got 12)"
scen ilv_not_power '{"volume": {"clen": 64}, "machine": {"p": 1, "ilv": 3}}' "machine.ilv: must be a power of two from 1 to 64 (got 3)"
scen clen_not_power '{"volume": {"clen": 100}}' "volume.clen: must be a power of two from 32 to 512 (got 100)"
scen sclen_ilv '{"volume": {"clen": 64}, "machine": {"p": 16, "ilv": 2}}' \
  "machine.ilv: sclen = clen / (p * ilv) must be at least 4" "give 2 (p * ilv at most 16)"
scen sclen_p '{"volume": {"clen": 32}, "machine": {"p": 16}}' \
  "machine.p: sclen = clen / (p * ilv) must be at least 4" "give 2 (p * ilv at most 8)"
scen clock_below_tmin '{"voxel_processor": {"clock_period_ns": 20}}' \
  "voxel_processor.clock_period_ns: setup violation at R4: figure 3.8 (external R3), max corner" "Tmin 25.00 ns > clock period 20.00 ns"
scen clock_r3_inside '{"voxel_processor": {"r3": "inside"}}' \
  "voxel_processor.clock_period_ns: setup violation at R4: figure 3.7 (R3 inside the AG)" "Tmin 32.25 ns > clock period 25.00 ns"
scen clock_min_corner_sram '{"voxel_processor": {"corner": "min", "sram_access_ns": 10, "clock_period_ns": 5}}' \
  "voxel_processor.clock_period_ns: setup violation at R4:" "min corner, 10.00 ns SRAM: Tmin 11.80 ns > clock period 5.00 ns"
scen clock_range '{"voxel_processor": {"clock_period_ns": 0.5}}' "voxel_processor.clock_period_ns: must be from 1 to 1000 (got 0.5)"
scen clock_word '{"voxel_processor": {"clock_period_ns": "fast"}}' \
  'voxel_processor.clock_period_ns: must be a number from 1 to 1000 or "tmin" (got "fast")'
scen trace_to_before_from '{"trace": {"from_us": 10, "to_us": 5}}' "trace.to_us: must not be below trace.from_us (got 5)"
scen trace_processor_p '{"machine": {"p": 4}, "volume": {"clen": 64}, "trace": {"processors": [0, 4]}}' \
  "trace.processors: each must be an integer from 0 to p-1 = 3 (got 4)"
scen trace_processor_negative '{"trace": {"processors": [-1]}}' "trace.processors: each must be an integer from 0 to p-1 = 15 (got -1)"
scen trace_processors_not_list '{"trace": {"processors": 5}}' "trace.processors: must be a list of processor numbers (got 5)"
# The parts, cost and energy coefficients (docs/cost.md): every one out of range, every list malformed.
scen parts_not_object '{"parts": 5}' "parts: must be an object (got 5)"
scen parts_unknown_section '{"parts": {"chips": {}}}' \
  "parts.chips: unknown key; allowed here: board, bus, central, chip, dsp, frame_buffer, link, r3, sram"
scen parts_price_negative '{"parts": {"chip": {"usd_per_mm2": -1}}}' "parts.chip.usd_per_mm2: must be from 0 to 10000 (got -1)"
scen parts_energy_string '{"parts": {"dsp": {"busy_nj_per_cycle": "lots"}}}' \
  'parts.dsp.busy_nj_per_cycle: must be a number from 0 to 1e+06 (got "lots")'
scen parts_power_pair_zero '{"parts": {"chip": {"io_per_power_pair": 0}}}' "parts.chip.io_per_power_pair: must be from 1 to 1000 (got 0)"
scen parts_depth_not_power '{"parts": {"sram": {"part_depth": 3000}}}' \
  "parts.sram.part_depth: must be a power of two from 1024 to 1073741824 (got 3000)"
scen parts_width_zero '{"parts": {"sram": {"part_width": 0}}}' "parts.sram.part_width: must be from 1 to 64 (got 0)"
scen parts_grades_empty '{"parts": {"sram": {"grades": []}}}' \
  "parts.sram.grades: must be a list of 1 to 64 grades {ns, operating_ma, usd_per_mbit}, fastest first (got [])"
scen parts_grade_not_object '{"parts": {"sram": {"grades": [20]}}}' \
  "parts.sram.grades[0]: must be an object {ns, operating_ma, usd_per_mbit} (got 20)"
scen parts_grade_order '{"parts": {"sram": {"grades": [{"ns": 20, "operating_ma": 100, "usd_per_mbit": 18}, {"ns": 15, "operating_ma": 110, "usd_per_mbit": 25}]}}}' \
  "parts.sram.grades[1].ns: must be above the grade before it (20): list the grades fastest first (got 15)"
scen parts_grade_current '{"parts": {"sram": {"grades": [{"ns": 20, "operating_ma": -5, "usd_per_mbit": 18}]}}}' \
  "parts.sram.grades[0].operating_ma: must be from 0 to 100000 (got -5)"
scen parts_grade_missing '{"parts": {"dsp": {"grades": [{"cycle_ns": 50}]}}}' "parts.dsp.grades[0].usd: missing: each grade gives cycle_ns, usd"
scen parts_grade_unknown '{"parts": {"dsp": {"grades": [{"cycle_ns": 50, "usd": 250, "mhz": 40}]}}}' \
  "parts.dsp.grades[0].mhz: unknown key; allowed here: cycle_ns, usd"
scen parts_standby_above '{"parts": {"sram": {"standby_ma": 150}}}' \
  "parts.sram.standby_ma: must not be above a grade's operating current (the 10 ns grade's 120 mA) (got 150)"
scen parts_static_negative '{"parts": {"board": {"static_w": -2}}}' "parts.board.static_w: must be from 0 to 10000 (got -2)"
scen parts_per_board_zero '{"parts": {"board": {"image_processors_per_board": 0}}}' \
  "parts.board.image_processors_per_board: must be from 1 to 128 (got 0)"
scen parts_supply_zero '{"parts": {"sram": {"supply_v": 0}}}' "parts.sram.supply_v: must be from 0.5 to 50 (got 0)"
scen parts_link_energy '{"parts": {"link": {"nj_per_byte": 1e7}}}' "parts.link.nj_per_byte: must be from 0 to 1e+06 (got 10000000.0)"
# Keys written twice, keys with control characters (the message stays one line), keys that do
# nothing for the volume they are given with, trace processors empty or repeated.
scen duplicate_key '{"machine": {"p": 4}, "machine": {"p": 8}}' "byte 23: duplicate key \"machine\" (first at byte 2)"
scen duplicate_nested '{"view": {"pixels": 8, "step": 1, "pixels": 9}}' "byte 35: duplicate key \"pixels\" (first at byte 11)"
scen duplicate_escaped '{"name": "a", "n\u0061me": "b"}' 'duplicate key "name" (first at byte 2)'
scen duplicate_after_comment '{"volume": {"kind": "sphere"}, /* "volume": 1, */ "volume": {"clen": 64}}' 'duplicate key "volume" (first at byte 2)'
scen key_with_nul '{"mach\u0000ine": {}}' 'mach\u0000ine: unknown key; allowed here:'
scen key_with_newline '{"view": {"pix\nels": 8}}' 'view.pix\nels: unknown key; allowed here: azimuth_deg'
scen key_with_tab '{"tr\tace": {}}' 'tr\tace: unknown key; allowed here:'
scen clen_with_nifti '{"volume": {"kind": "nifti", "file": "x.nii", "clen": 64}}' \
  "volume.clen: a nifti volume takes its edge from its file (padded to a power of two): leave volume.clen out (got 64)"
scen remap_generated '{"volume": {"kind": "head", "remap_labels": true}}' \
  "volume.remap_labels: only a nifti volume's label map (volume.labels) is remapped (got true)"
scen remap_without_labels '{"volume": {"kind": "nifti", "file": "x.nii", "remap_labels": false}}' \
  "volume.remap_labels: only a nifti volume's label map (volume.labels) is remapped (got false)"
scen seed_for_head '{"volume": {"kind": "head", "seed": 7}}' "volume.seed: only the smooth and random volumes take a seed (volume.kind is head) (got 7)"
scen classify_generated '{"volume": {"kind": "sphere", "classify": "auto"}}' \
  'volume.classify: only a nifti volume without a label map (volume.labels) is classified by its values (got "auto")'
scen classify_word '{"volume": {"kind": "nifti", "file": "x.nii", "classify": "otsu"}}' \
  'volume.classify: must be "auto", "none" or a list of 1 to 255 increasing value edges from 1 to 4095 (got "otsu")'
scen classify_decreasing '{"volume": {"kind": "nifti", "file": "x.nii", "classify": [800, 400]}}' \
  'volume.classify: must be "auto", "none" or a list of 1 to 255 increasing value edges from 1 to 4095 (got [800,400])'
scen classify_range '{"volume": {"kind": "nifti", "file": "x.nii", "classify": [0]}}' 'volume.classify: must be "auto"'
scen trace_processors_empty '{"trace": {"events": true, "processors": []}}' \
  "trace.processors: must name at least one processor (leave the key out for all) (got [])"
scen trace_processors_twice '{"trace": {"events": true, "processors": [1, 2, 1]}}' "trace.processors: names processor 1 twice (got [1,2,1])"
# Faults and checks (docs/faults.md).
scen fault_unknown '{"faults": {"bit_flip": {}}}' "faults.bit_flip: unknown key; allowed here:" "sram_bit_flip"
scen fault_flip_key '{"faults": {"sram_bit_flip": {"voxel": [1, 2, 3], "bits": 3}}}' "faults.sram_bit_flip.bits: unknown key"
scen fault_flip_bit '{"faults": {"sram_bit_flip": {"voxel": [1, 2, 3], "bit": 20}}}' "faults.sram_bit_flip.bit: must be from 0 to 19 (got 20)"
scen fault_flip_voxel '{"faults": {"sram_bit_flip": {"voxel": [1, 2]}}}' "faults.sram_bit_flip.voxel: must be [x, y, z] (got [1,2])"
scen fault_flip_outside '{"volume": {"clen": 64}, "machine": {"p": 4}, "faults": {"sram_bit_flip": {"voxel": [1, 2, 64]}}}' \
  "faults.sram_bit_flip.voxel: each coordinate must be an integer from 0 to clen-1 = 63 (got 64)"
scen fault_flip_processor '{"faults": {"sram_bit_flip": {"processor": 16, "voxel": [1, 2, 3]}}}' "faults.sram_bit_flip.processor: must be from 0 to 15 (got 16)"
scen fault_upset_chip '{"faults": {"controller_upset": {"chip": "cpu"}}}' "faults.controller_upset.chip: must be one of ag, vi, si (got \"cpu\")"
scen fault_drop_ring '{"machine": {"p": 1}, "volume": {"clen": 64}, "faults": {"drop_message": {"link": 0}}}' "faults.drop_message: needs a ring: p at least 2"
scen fault_drop_direction '{"faults": {"drop_message": {"direction": "left"}}}' "faults.drop_message.direction: must be one of up, down (got \"left\")"
scen fault_stuck_time '{"faults": {"stuck_link": {"at_us": -1}}}' "faults.stuck_link.at_us: must be from 0 to 1e+09 (got -1)"
scen check_watchdog '{"checks": {"watchdog_us": -5}}' "checks.watchdog_us: must be from 0 to 1e+09 (got -5)"
scen check_lockstep_type '{"checks": {"lockstep": 1}}' "checks.lockstep: must be true or false (got 1)"
scen reuse_loading_type '{"machine": {"reuse_loading": "yes"}}' 'machine.reuse_loading: must be true or false (got "yes")'
scen instruction_fifo_0 '{"voxel_processor": {"instruction_fifo_depth": 0}}' "voxel_processor.instruction_fifo_depth: must be from 1 to 15 (got 0)"
scen instruction_fifo_16 '{"voxel_processor": {"instruction_fifo_depth": 16}}' "voxel_processor.instruction_fifo_depth: must be from 1 to 15 (got 16)"
scen result_fifo_0 '{"voxel_processor": {"result_fifo_depth": 0}}' "voxel_processor.result_fifo_depth: must be from 1 to 63 (got 0)"
scen result_fifo_64 '{"voxel_processor": {"result_fifo_depth": 64}}' "voxel_processor.result_fifo_depth: must be from 1 to 63 (got 64)"
scen nifti_without_file '{"volume": {"kind": "nifti"}}' "volume.file: is required when volume.kind is nifti"
scen file_for_generated '{"volume": {"kind": "head", "file": "x.nii"}}' "volume.file: only a nifti volume reads files"

# Not a scenario at all.
scen not_json 'machine p = 4' "not valid JSON (byte 1)"
scen trailing_comma '{"machine": {"p": 4,}}' "not valid JSON (byte 21)"
scen top_level_array '[1, 2]' "(top level): must be an object"
scen top_level_number '42' "(top level): must be an object"
scen empty_file '' "empty file (a scenario is a JSON object"
bad "scenario missing_file" "$dir/missing.json: cannot open" -- run "$dir/missing.json" --out "$dir/out-missing"
bad "scenario is_a_directory" "$dir: cannot open: is a directory" -- validate "$dir"

# --set overrides.
scen set_without_equals '{}' "--set machine.p: must be key.path=value" -- --set machine.p
scen set_without_key '{}' "--set =4: must be key.path=value" -- --set =4
scen set_empty_path_part '{}' "--set machine..p=4: must be key.path=value" -- --set machine..p=4
scen set_through_number '{"machine": {"p": 4}}' "machine.p: is not an object, cannot set machine.p.x" -- --set machine.p.x=1
scen set_through_string '{"name": "n"}' "name: is not an object, cannot set name.first" -- --set name.first=1
scen set_unknown_key '{}' "machine.q: unknown key; allowed here: ilv, p, reuse_loading" -- --set machine.q=1
scen set_out_of_range '{}' "machine.p: must be a power of two from 1 to 128 (got 3)" -- --set machine.p=3

# Sweeps: refused as a whole when a list is empty or the sweep is not an object.
scen sweep_empty_list '{"sweep": {"machine.p": []}}' "sweep.machine.p: must be a non-empty list of values (got [])"
scen sweep_not_list '{"sweep": {"machine.p": 4}}' "sweep.machine.p: must be a non-empty list of values (got 4)"
scen sweep_not_object '{"sweep": [1]}' "sweep: must be an object of key.path: [values] (got [1])"
printf '%s' '{"volume": {"kind": "sphere", "clen": 32}, "machine": {"p": 1}}' > "$dir/no_sweep.json"
bad "sweep without a sweep" "$dir/no_sweep.json: sweep: the scenario has no sweep" -- sweep "$dir/no_sweep.json" --out "$dir"
printf '%s' '{"machine": {"p": 3}, "sweep": {"machine.ilv": [1, 2]}}' > "$dir/bad_base.json"
bad "sweep of a bad base scenario" "$dir/bad_base.json: machine.p: must be a power of two" -- sweep "$dir/bad_base.json" --out "$dir"
scen clocking_bad '{"voxel_processor": {"sram_access_ns": 0}}' "voxel_processor.sram_access_ns: must be from 1 to 1000 (got 0)"
bad "clocking of a bad scenario" "$dir/clocking_bad.json: voxel_processor.sram_access_ns: must be from 1 to 1000" \
  -- clocking "$dir/clocking_bad.json"

printf '%s' '{"volume": {"kind": "sphere", "clen": 32}, "machine": {"p": 1}, "sweep": {"machine.q": [1, 2]}}' > "$dir/sweep_key.json"
bad "sweep over a key that does not exist" "$dir/sweep_key.json: machine.q: unknown key; allowed here: ilv, p, reuse_loading" -- sweep "$dir/sweep_key.json" --out "$dir"
# A sweep whose one point is invalid: that row fails with its error, the other runs, exit 1.
cases=$((cases + 1))
mkdir "$dir/sweep"
printf '%s' '{"volume": {"kind": "sphere", "clen": 32}, "machine": {"p": 1}, "view": {"pixels": 4},
  "sweep": {"voxel_processor.clock_period_ns": [25, 20]}}' > "$dir/sweep.json"
timeout 60 "$bin" sweep "$dir/sweep.json" --out "$dir/sweep" --jobs 2 > "$dir/sweep.txt" 2>&1
rc=$?
why=""
[ "$rc" -eq 1 ] || why+="; exit $rc, expected 1"
grep -q '^0,"voxel_processor.clock_period_ns=25",ok,' "$dir/sweep/sweep.csv" || why+="; the valid point's row is not ok"
grep -q '^1,"voxel_processor.clock_period_ns=20",failed,.*voxel_processor.clock_period_ns: setup violation at R4' \
  "$dir/sweep/sweep.csv" || why+="; the invalid point's row does not fail with its error"
[ -s "$dir/sweep/run0/stats.json" ] || why+="; no run0/stats.json"
[ -e "$dir/sweep/run1" ] && why+="; the failed run left run1/"
compgen -G "$dir/sweep/run1.part-*" > /dev/null && why+="; the failed run left a staging directory"
grep -q "run 1 failed: voxel_processor.clock_period_ns=20" "$dir/sweep.txt" || why+="; the summary does not name the failed run"
if [ -n "$why" ]; then
  bad_case "sweep with an invalid point${why}: $(cat "$dir/sweep.txt" "$dir/sweep/sweep.csv" 2> /dev/null)"
else
  ok "sweep with an invalid point: exit 1, row 1 failed with its setup violation, row 0 ok"
fi

# ---------------------------------------------------------------------------------------------
# NIfTI volume and label files, made here (no binary files in the repository).
mkdir "$dir/v"
/usr/bin/python3 - "$dir/v" <<'PY' || bad_case "cannot make the NIfTI files"
import gzip, os, struct, sys
d = sys.argv[1]
def hdr(dims=(3, 4, 4, 4), datatype=2, bitpix=8, vox=352.0, slope=1.0, inter=0.0, magic=b"n+1\0", size=348,
        pixdim=(1.0, 1.0, 1.0)):
    h = bytearray(352)
    struct.pack_into("<i", h, 0, size)
    struct.pack_into("<8h", h, 40, *(list(dims) + [1] * (8 - len(dims))))
    struct.pack_into("<hh", h, 70, datatype, bitpix)
    struct.pack_into("<4f", h, 76, 1.0, *pixdim)
    struct.pack_into("<fff", h, 108, vox, slope, inter)
    h[344:348] = magic
    return bytes(h)
def nii(values=None, fmt="B", **kw):
    dims = kw.get("dims", (3, 4, 4, 4))
    if values is None:
        values = [i % 7 for i in range(dims[1] * dims[2] * dims[3])]
    return hdr(**kw) + struct.pack("<%d%s" % (len(values), fmt), *values)
def put(name, data):
    with open(os.path.join(d, name), "wb") as f:
        f.write(data)
good = nii()
gz = gzip.compress(good)
corrupt = bytearray(gz)
corrupt[20:30] = b"\xff" * 10
files = {
    "good.nii": good,
    "empty.nii": b"",
    "short_header.nii": good[:100],
    "not_nifti.nii": b"hello, this is not a NIfTI file\n" * 20,
    "big_endian_garbage.nii": struct.pack(">i", 349) + bytes(400),
    "wrong_magic.nii": nii(magic=b"abc\0"),
    "pair_magic.nii": nii(magic=b"ni1\0"),
    "dim0_2.nii": nii(dims=(2, 4, 4, 1)),
    "dim0_8.nii": hdr(dims=(8, 4, 4, 4)) + bytes(64),
    "zero_dim.nii": hdr(dims=(3, 0, 4, 4)),
    "negative_dim.nii": hdr(dims=(3, 4, -4, 4)),
    "huge_dim.nii": hdr(dims=(3, 600, 4, 4)),
    "time_series.nii": nii(dims=(4, 4, 4, 4, 2), values=list(range(128))),
    "rgb.nii": hdr(datatype=128, bitpix=24) + bytes(192),
    "bitpix.nii": nii(bitpix=16),
    "vox_offset.nii": nii(vox=100.0),
    "nan_slope.nii": nii(slope=float("nan")),
    "short_data.nii": good[:352 + 30],
    "nan_sample.nii": nii(datatype=16, bitpix=32, fmt="f", values=[float("nan")] + [1.0] * 63),
    "plain.nii.gz": b"this is not gzip\n" * 30,
    "truncated.nii.gz": gz[:len(gz) // 2],
    "truncated_header.nii.gz": gz[:12],
    "corrupt.nii.gz": bytes(corrupt),
    "labels_8.nii": nii(dims=(3, 8, 8, 8), values=[0] * 512),
    "labels_300.nii": nii(datatype=4, bitpix=16, fmt="h", values=[300] + [1] * 63),
    "labels_negative.nii": nii(datatype=4, bitpix=16, fmt="h", values=[-1] + [1] * 63),
    "labels_fraction.nii": nii(datatype=16, bitpix=32, fmt="f", values=[1.5] + [1.0] * 63),
    "values_8.nii": nii(dims=(3, 8, 8, 8), values=[i % 5 for i in range(512)]),
    "many_labels.nii": nii(dims=(3, 8, 8, 8), datatype=4, bitpix=16, fmt="h", values=list(range(512))),
    "labels_3e9.nii": nii(datatype=16, bitpix=32, fmt="f", values=[3e9] + [1.0] * 63),
    "labels_1e300.nii": nii(datatype=64, bitpix=64, fmt="d", values=[1e300] + [1.0] * 63),
    "pixdim_zero.nii": nii(pixdim=(0.0, 0.0, 0.0)),
    "pixdim_negative.nii": nii(pixdim=(1.0, -1.0, 1.0)),
    "pixdim_nan.nii": nii(pixdim=(1.0, 1.0, float("nan"))),
    "anisotropic.nii": nii(pixdim=(1.0, 1.0, 4.0)),
    # A slice pads to 512^3 (512 times its voxels); a small .nii.gz whose header asks 1 GiB.
    "slice.nii": hdr(dims=(3, 512, 512, 1)) + bytes(512 * 512),
    "huge_header.nii.gz": gzip.compress(hdr(dims=(3, 512, 512, 512), datatype=64, bitpix=64)),
}
for name, data in files.items():
    put(name, data)
PY
v=$dir/v
printf '%s' '{"volume": {"kind": "nifti"}, "machine": {"p": 1}, "view": {"pixels": 4}}' > "$dir/nifti.json"
# vol NAME FILE FRAGMENT... [-- MORE_ARGS...]: div2a run nifti.json with volume.file=FILE.
vol() {
  local name=$1 file=$2 frags=()
  shift 2
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do frags+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  bad "volume $name" "${frags[@]}" -- run "$dir/nifti.json" --set volume.file="$file" "$@" --out "$dir/out-v-$name"
}
# The control: the good file renders (so that each bad file differs from it in its defect only).
"$bin" run "$dir/nifti.json" --set volume.file="$v/good.nii" --out "$dir/out-good" > "$dir/good.txt" 2>&1 \
  && [ -s "$dir/out-good/stats.json" ] && ok "control: good.nii renders" || bad_case "control: good.nii: $(cat "$dir/good.txt")"

vol empty "$v/empty.nii" "$v/empty.nii: empty file"
vol missing "$v/missing.nii" "$v/missing.nii: cannot open"
vol directory "$v" "$v: cannot open: is a directory"
mkfifo "$v/pipe.nii" "$v/pipe.json"
vol named_pipe "$v/pipe.nii" "$v/pipe.nii: cannot open: is a named pipe, not a regular file"
vol labels_named_pipe "$v/good.nii" "$v/pipe.nii: cannot open: is a named pipe, not a regular file" -- --set volume.labels="$v/pipe.nii"
bad "scenario named_pipe" "$v/pipe.json: cannot open: is a named pipe, not a regular file" -- validate "$v/pipe.json"
vol pixdim_zero "$v/pixdim_zero.nii" "$v/pixdim_zero.nii: byte 80: pixdim[1..3] must be positive voxel sizes (got 0 x 0 x 0)"
vol pixdim_negative "$v/pixdim_negative.nii" "$v/pixdim_negative.nii: byte 80: pixdim[1..3] must be positive voxel sizes (got 1 x -1 x 1)"
vol pixdim_nan "$v/pixdim_nan.nii" "$v/pixdim_nan.nii: byte 80: pixdim[1..3] must be positive voxel sizes (got 1 x 1 x nan)"
vol anisotropic "$v/anisotropic.nii" "$v/anisotropic.nii: byte 80: the voxels are 1 x 1 x 4, not cubic: the machine's grid is isotropic"
vol labels_3e9 "$v/good.nii" "$v/labels_3e9.nii: label 3000000000 is above 255: labels must be 0 to 255 unless remapped" \
  -- --set volume.labels="$v/labels_3e9.nii"
vol labels_1e300 "$v/good.nii" "$v/labels_1e300.nii: label 1e+300 is above 2^53, beyond an exact integer" \
  -- --set volume.labels="$v/labels_1e300.nii" --set volume.remap_labels=true
vol slice "$v/slice.nii" "$v/slice.nii: 512 x 512 x 1 pads to 512^3, 512 times its voxels (at most 64)"
vol huge_header "$v/huge_header.nii.gz" \
  "$v/huge_header.nii.gz: 512 x 512 x 512 samples of 8 bytes are 1024 MiB, more than the 512 MiB a volume file may hold (refused before it is read)"
vol name_with_nul "\"$v/good.nii\\u0000.evil\"" "$v/good.nii\\u0000.evil: a file name with a control character (newline, NUL, ...) is refused"
vol short_header "$v/short_header.nii" "$v/short_header.nii: truncated header (100 of 348 bytes)"
vol not_nifti "$v/not_nifti.nii" "$v/not_nifti.nii: byte 0: sizeof_hdr is not 348: not a NIfTI-1 file"
vol sizeof_hdr "$v/big_endian_garbage.nii" "$v/big_endian_garbage.nii: byte 0: sizeof_hdr is not 348"
vol wrong_magic "$v/wrong_magic.nii" "$v/wrong_magic.nii: byte 344: wrong magic (expected \"n+1\")"
vol pair_magic "$v/pair_magic.nii" "$v/pair_magic.nii: byte 344: a .hdr/.img pair (magic ni1); only single-file .nii is read"
vol dim0_2 "$v/dim0_2.nii" "$v/dim0_2.nii: byte 40: dim[0] = 2, must be 3 to 7"
vol dim0_8 "$v/dim0_8.nii" "$v/dim0_8.nii: byte 40: dim[0] = 8, must be 3 to 7"
vol zero_dim "$v/zero_dim.nii" "$v/zero_dim.nii: byte 42: dimensions 0 x 4 x 4 must each be 1 to 512"
vol negative_dim "$v/negative_dim.nii" "$v/negative_dim.nii: byte 42: dimensions 4 x -4 x 4 must each be 1 to 512"
vol huge_dim "$v/huge_dim.nii" "$v/huge_dim.nii: byte 42: dimensions 600 x 4 x 4 must each be 1 to 512"
vol time_series "$v/time_series.nii" "$v/time_series.nii: byte 48: dim[4] must be 1: only one 3-D volume is read"
vol datatype "$v/rgb.nii" "$v/rgb.nii: byte 70: datatype 128 is not supported (8/16/32-bit integers, 32/64-bit floats)"
vol bitpix "$v/bitpix.nii" "$v/bitpix.nii: byte 72: bitpix 16 does not match datatype 2 (8 bits)"
vol vox_offset "$v/vox_offset.nii" "$v/vox_offset.nii: byte 108: vox_offset must be a whole number of bytes from 348 to 1e6"
vol nan_slope "$v/nan_slope.nii" "$v/nan_slope.nii: byte 112: scl_slope and scl_inter must be finite numbers"
vol short_data "$v/short_data.nii" "$v/short_data.nii: truncated: 382 bytes, the header needs 416"
vol nan_sample "$v/nan_sample.nii" "$v/nan_sample.nii: a sample is not a finite number"
vol gz_not_gzip "$v/plain.nii.gz" "$v/plain.nii.gz: byte 0: sizeof_hdr is not 348: not a NIfTI-1 file (nor gzip"
vol gz_truncated "$v/truncated.nii.gz" "$v/truncated.nii.gz: truncated gzip stream: it ends after" "uncompressed bytes"
vol gz_truncated_header "$v/truncated_header.nii.gz" "$v/truncated_header.nii.gz: truncated gzip stream"
vol gz_corrupt "$v/corrupt.nii.gz" "$v/corrupt.nii.gz: corrupt gzip stream ("
vol too_small_for_p "$v/good.nii" "$v/good.nii: the volume pads to 32^3, too small for machine.p: sclen = clen / (p * ilv) must be at least 4" \
  -- --set machine.p=16
vol labels_dimensions "$v/good.nii" "$v/labels_8.nii: labels are 8 x 8 x 8 but $v/good.nii is 4 x 4 x 4" \
  -- --set volume.labels="$v/labels_8.nii"
vol labels_above_255 "$v/good.nii" "$v/labels_300.nii: label 300 is above 255: labels must be 0 to 255 unless remapped (volume.remap_labels" \
  -- --set volume.labels="$v/labels_300.nii"
vol labels_negative "$v/good.nii" "$v/labels_negative.nii: labels must be non-negative integers (got -1)" \
  -- --set volume.labels="$v/labels_negative.nii"
vol labels_fraction "$v/good.nii" "$v/labels_fraction.nii: labels must be non-negative integers (got 1.5)" \
  -- --set volume.labels="$v/labels_fraction.nii"
vol labels_too_many "$v/values_8.nii" "$v/many_labels.nii: 511 labels; at most 255 fit the 8-bit segment numbers" \
  -- --set volume.labels="$v/many_labels.nii" --set volume.remap_labels=true
vol labels_bad_file "$v/good.nii" "$v/short_header.nii: truncated header (100 of 348 bytes)" \
  -- --set volume.labels="$v/short_header.nii"
bad "volume file through --set" "$v/wrong_magic.nii: byte 344: wrong magic" \
  -- run "$dir/nifti.json" --set volume.file="$v/wrong_magic.nii" --out "$dir/out-cli-nifti"
bad "labels through --set" "$v/labels_300.nii: label 300 is above 255" \
  -- run "$dir/nifti.json" --set volume.file="$v/good.nii" --set volume.labels="$v/labels_300.nii" --out "$dir/out-cli-labels"
# validate makes every check run makes before it simulates: the volume files too.
valvol() {
  local name=$1 file=$2 frags=()
  shift 2
  while [ $# -gt 0 ] && [ "$1" != "--" ]; do frags+=("$1"); shift; done
  [ $# -gt 0 ] && shift
  bad "validate $name" "${frags[@]}" -- validate "$dir/nifti.json" --set volume.file="$file" "$@"
}
valvol missing "$v/missing.nii" "$v/missing.nii: cannot open"
valvol nan_sample "$v/nan_sample.nii" "$v/nan_sample.nii: a sample is not a finite number"
valvol labels_dimensions "$v/good.nii" "$v/labels_8.nii: labels are 8 x 8 x 8 but $v/good.nii is 4 x 4 x 4" \
  -- --set volume.labels="$v/labels_8.nii"
valvol labels_too_many "$v/values_8.nii" "$v/many_labels.nii: 511 labels; at most 255 fit the 8-bit segment numbers" \
  -- --set volume.labels="$v/many_labels.nii" --set volume.remap_labels=true
valvol too_small_for_p "$v/good.nii" "$v/good.nii: the volume pads to 32^3, too small for machine.p: sclen = clen / (p * ilv) must be at least 4" \
  -- --set machine.p=16
valvol anisotropic "$v/anisotropic.nii" "$v/anisotropic.nii: byte 80: the voxels are 1 x 1 x 4, not cubic"
bad "validate a bit flip of a voxel not stored" "faults.sram_bit_flip.voxel: must be a voxel that processor 0 stores" \
  -- validate "$src/scenarios/small_test.json" --set 'faults.sram_bit_flip={"processor":0,"voxel":[63,63,63],"bit":3}'
printf '%s' '{"volume": {"kind": "sphere", "clen": 32}, "machine": {"p": 1}, "sweep": {"machine.q": [1, 2]}}' > "$dir/sweep_unknown.json"
bad "validate a sweep over an unknown key" "$dir/sweep_unknown.json: machine.q: unknown key; allowed here: ilv, p, reuse_loading" -- validate "$dir/sweep_unknown.json"

# ---------------------------------------------------------------------------------------------
# The command line: subcommands, unknown options, missing values, out-of-range options; the old
# top-level flags say what replaces them.
good=$src/scenarios/small_test.json
touch "$dir/a_file"
bad "cli no subcommand" "a subcommand is needed: run, validate, sweep, sensitivity, search, clocking, vp-check, netlist, keys, schema (see div2a --help)" --
bad "cli unknown option" "unknown option '--frobnicate' (see div2a --help)" -- --frobnicate 1
bad "cli unknown option last" "unknown option '--frobnicate' (see div2a --help)" -- --frobnicate
bad "cli unknown subcommand" "unknown subcommand 'render' (run, validate, sweep, sensitivity, search, clocking, vp-check, netlist, keys, schema; see div2a --help)" -- render
bad "cli old --clen" "--clen: the flag interface is gone: use div2a run SCENARIO --set volume.clen=N" -- --clen 64
bad "cli old --vp-check" "--vp-check: the flag interface is gone: use div2a vp-check" -- --vp-check --rays 4
bad "cli old --clocking" "--clocking: the flag interface is gone: use div2a clocking [SCENARIO]" -- --clocking
bad "cli old --nifti" "--nifti: the flag interface is gone: use div2a run SCENARIO --set volume.kind=nifti --set volume.file=FILE" \
  -- --nifti "$v/good.nii"
bad "vp-check --rays abc" "--rays: must be an integer from 1 to 16777216 (got 'abc')" -- vp-check --rays abc
bad "vp-check --rays 0" "--rays: must be an integer from 1 to 16777216 (got '0')" -- vp-check --rays 0
bad "vp-check --seed -1" "--seed: must be an integer from 0 to 2147483647 (got '-1')" -- vp-check --seed -1
bad "vp-check --seed 1x" "--seed: must be an integer from 0 to 2147483647 (got '1x')" -- vp-check --seed 1x
bad "vp-check --threshold 4096" "--threshold: must be an integer from 0 to 4095 (got '4096')" -- vp-check --threshold 4096
bad "vp-check --proc p" "processor: must be from 0 to p-1 = 3 (got 4)" -- vp-check --set volume.clen=32 --set machine.p=4 --proc 4
bad "vp-check --volume cube" "--volume: must be head, sphere, marschner-lobb, smooth or random (got 'cube')" -- vp-check --volume cube
bad "vp-check bad scenario key" "(defaults): machine.p: must be a power of two from 1 to 128 (got 3)" -- vp-check --set machine.p=3
bad "vp-check --vcd missing dir" "--vcd: the directory /nonexistent-dir does not exist or is not writable" \
  -- vp-check --set volume.clen=32 --set machine.p=1 --rays 1 --vcd /nonexistent-dir/x.vcd
bad "vp-check missing value" "--rays: needs a value (see div2a vp-check --help)" -- vp-check --rays
bad "clocking bad scenario key" "(defaults): voxel_processor.sram_access_ns: must be from 1 to 1000 (got 0)" \
  -- clocking --set voxel_processor.sram_access_ns=0
bad "cli --out without parent" "--out: the directory /nonexistent-dir does not exist or is not writable" \
  -- run "$good" --set view.pixels=4 --out /nonexistent-dir/frame
bad "cli --out a file" "--out: $dir/a_file is not a writable directory" -- run "$good" --set view.pixels=4 --out "$dir/a_file"
bad "cli --out empty" "--out: must name a directory (got '')" -- run "$good" --set view.pixels=4 --out ""
bad "run without a scenario" "run: needs a scenario file (see div2a run --help)" -- run
bad "validate without a scenario" "validate: needs a scenario file (see div2a validate --help)" -- validate
bad "sweep without a scenario" "sweep: needs a scenario file (see div2a sweep --help)" -- sweep
bad "run unknown option" "unknown option '--pixels' (see div2a run --help)" -- run "$good" --pixels 4 --out "$dir/out-run-opt"
bad "run unknown option first" "unknown option '--foo' (see div2a run --help)" -- run --foo "$good" --out "$dir/out-run-foo"
bad "run stray argument" "unexpected argument '$good' (see div2a run --help)" -- run "$good" "$good" --out "$dir/out-run-stray"
bad "run --set without value" "--set: needs a value (see div2a run --help)" -- run "$good" --set
bad "run --out without value" "--out: needs a value (see div2a run --help)" -- run "$good" --out
bad "validate --out" "unknown option '--out' (see div2a validate --help)" -- validate "$good" --out "$dir/x"
bad "validate --no-progress" "unknown option '--no-progress' (see div2a validate --help)" -- validate "$good" --no-progress
bad "clocking unknown option" "unknown option '--sram-ns' (see div2a clocking --help)" -- clocking "$good" --sram-ns 15
touch "$dir/div2a-out"  # a file where the default output folder would go
bad "run without a default output folder" "--out: not given, and the default div2a-out/small_test needs a folder div2a-out here, which cannot be made (give --out DIR)" \
  -- run "$good" --set view.pixels=4
rm -f "$dir/div2a-out"
bad "run --out without parent" "--out: the directory /nonexistent-dir does not exist or is not writable" \
  -- run "$good" --set view.pixels=4 --out /nonexistent-dir/frame
bad "sweep --jobs 0" "--jobs: must be an integer from 1 to 64 (got '0')" -- sweep "$dir/sweep.json" --jobs 0
bad "sweep --jobs 65" "--jobs: must be an integer from 1 to 64 (got '65')" -- sweep "$dir/sweep.json" --jobs 65
bad "sweep --jobs missing" "--jobs: needs a value (see div2a sweep --help)" -- sweep "$dir/sweep.json" --jobs
bad "sweep unknown option" "unknown option '--set' (see div2a sweep --help)" -- sweep "$dir/sweep.json" --set machine.p=2
bad "--set a parts coefficient" "parts.frame_buffer.nj_per_write: must be from 0 to 1e+06 (got -1)" \
  -- run "$good" --set parts.frame_buffer.nj_per_write=-1 --out "$dir/out-parts-set"
bad "sweep --out without parent" "--out: the directory $dir/nope does not exist or is not writable" \
  -- sweep "$dir/sweep.json" --out "$dir/nope/deeper"
# The sweep's options for listing, slices, gathering and Slurm ($dir/sweep.json has points 0 and 1).
bad "sweep --points past the list" "--points: must be I, I-J or a list of them with 0 <= I <= J <= 1, the points of $dir/sweep.json (got 2)" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --points 2
bad "sweep --points range past the list" "--points: must be I, I-J or a list of them with 0 <= I <= J <= 1, the points of $dir/sweep.json (got 1-5)" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --points 1-5
bad "sweep --points backwards" "(got 1-0)" -- sweep "$dir/sweep.json" --out "$dir/pts" --points 1-0
bad "sweep --points word" "--points: must be I, I-J or a list of them (0-3,7), ascending point indices as div2a sweep FILE --list prints them (got 'one')" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --points one
bad "sweep --points negative" "--points: must be I, I-J or a list of them (0-3,7), ascending point indices as div2a sweep FILE --list prints them (got '-1')" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --points=-1
bad "sweep --points open" "(got '1-')" -- sweep "$dir/sweep.json" --out "$dir/pts" --points 1-
bad "sweep --points empty" "(got '')" -- sweep "$dir/sweep.json" --out "$dir/pts" --points ""
bad "sweep --points missing" "--points: needs a value (see div2a sweep --help)" -- sweep "$dir/sweep.json" --points
bad "sweep --points list backwards" "(got '1,0')" -- sweep "$dir/sweep.json" --out "$dir/pts" --points 1,0
bad "sweep --points list with a hole" "(got '0,,1')" -- sweep "$dir/sweep.json" --out "$dir/pts" --points 0,,1
bad "sweep --slurm --points past the list" "--points: must be I, I-J or a list of them with 0 <= I <= J <= 1, the points of $dir/sweep.json (got 0,7)" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --slurm --points 0,7 --dry-run
bad "sweep --missing of no directory" "--out: $dir/pts is not a directory (--missing reruns the points of the sweep there)" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --missing
mkdir "$dir/no_sweep_dir"
bad "sweep --missing of a directory without a sweep" "--missing: $dir/no_sweep_dir holds no sweep (no sweep.scenario.json)" \
  -- sweep "$dir/sweep.json" --out "$dir/no_sweep_dir" --missing
"$bin" sweep "$dir/sweep.json" --out "$dir/half" --points 0 > /dev/null 2>&1 || bad_case "--points 0 of sweep.json failed"
sed 's/\[25, 20\]/[25, 30]/' "$dir/sweep.json" > "$dir/sweep_other.json"
bad "sweep --missing with another sweep file" "$dir/sweep_other.json: is not the sweep file the runs in $dir/half were made from" \
  -- sweep "$dir/sweep_other.json" --out "$dir/half" --missing
bad "sweep --slurm --points with another sweep file" "$dir/sweep_other.json: is not the sweep file the runs in $dir/half were made from" \
  -- sweep "$dir/sweep_other.json" --out "$dir/half" --slurm --points 1
bad "sweep --missing and --points" "--points excludes --missing (see div2a sweep --help)" -- sweep "$dir/sweep.json" --missing --points 0
bad "sweep --missing and --gather" "--missing excludes --gather (see div2a sweep --help)" -- sweep "$dir/sweep.json" --missing --gather
bad "sweep --points of a bad sweep" "$dir/sweep_key.json: machine.q: unknown key" -- sweep "$dir/sweep_key.json" --out "$dir/pts" --points 0
bad "sweep --list and --points" "--list excludes --points (see div2a sweep --help)" -- sweep "$dir/sweep.json" --list --points 0
bad "sweep --list and --out" "--out excludes --list (see div2a sweep --help)" -- sweep "$dir/sweep.json" --list --out "$dir/pts"
bad "sweep --list of a bad sweep" "$dir/sweep_key.json: machine.q: unknown key" -- sweep "$dir/sweep_key.json" --list
bad "sweep --list of no sweep" "$dir/no_sweep.json: sweep: the scenario has no sweep" -- sweep "$dir/no_sweep.json" --list
bad "sweep --gather and --points" "--points excludes --gather (see div2a sweep --help)" -- sweep "$dir/sweep.json" --points 0 --gather
bad "sweep --gather and --jobs" "--jobs excludes --gather (see div2a sweep --help)" -- sweep "$dir/sweep.json" --gather --jobs 2
bad "sweep --gather of no directory" "--out: $dir/pts is not a directory (--gather reads the runs a sweep left there)" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --gather
bad "sweep --gather of a file" "--out: $dir/a_file is not a directory" -- sweep "$dir/sweep.json" --out "$dir/a_file" --gather
bad "sweep --gather of a bad sweep" "$dir/sweep_key.json: machine.q: unknown key" -- sweep "$dir/sweep_key.json" --out "$dir" --gather
bad "sweep --chunk without --slurm" "--chunk requires --slurm (see div2a sweep --help)" -- sweep "$dir/sweep.json" --chunk 2
bad "sweep --dry-run without --slurm" "--dry-run requires --slurm (see div2a sweep --help)" -- sweep "$dir/sweep.json" --dry-run
bad "sweep --wait without --slurm" "--wait requires --slurm (see div2a sweep --help)" -- sweep "$dir/sweep.json" --wait
bad "sweep --sbatch-option without --slurm" "--sbatch-option requires --slurm (see div2a sweep --help)" \
  -- sweep "$dir/sweep.json" --sbatch-option=--time=5
bad "sweep --slurm and --gather" "--gather excludes --slurm (see div2a sweep --help)" -- sweep "$dir/sweep.json" --slurm --gather
bad "sweep --slurm and --jobs" "--jobs excludes --slurm (see div2a sweep --help)" -- sweep "$dir/sweep.json" --slurm --jobs 2
bad "sweep --slurm --dry-run and --wait" "--dry-run excludes --wait (see div2a sweep --help)" \
  -- sweep "$dir/sweep.json" --slurm --dry-run --wait
bad "sweep --slurm --chunk 0" "--chunk: must be an integer from 1 to 100000 (got '0')" -- sweep "$dir/sweep.json" --slurm --chunk 0 --dry-run
bad "sweep --slurm --chunk word" "--chunk: must be an integer from 1 to 100000 (got 'two')" -- sweep "$dir/sweep.json" --slurm --chunk two
bad "sweep --slurm --sbatch-option no option" "--sbatch-option: must be one sbatch option on one line, such as --time=30 (got 'time=5')" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --slurm --sbatch-option=time=5
bad "sweep --slurm --sbatch-option two lines" "--sbatch-option: must be one sbatch option on one line, such as --time=30 (got '--time=5\\n--mem=1')" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --slurm --sbatch-option="--time=5
--mem=1"
bad "sweep --slurm --out with a blank" "--out: $dir/a b: a path with blanks, quotes, backslashes or % cannot be an #SBATCH --output (--slurm)" \
  -- sweep "$dir/sweep.json" --out "$dir/a b" --slurm
bad "sweep --slurm --out without parent" "--out: the directory $dir/nope does not exist or is not writable" \
  -- sweep "$dir/sweep.json" --out "$dir/nope/deeper" --slurm
bad "sweep --slurm of a bad sweep" "$dir/sweep_key.json: machine.q: unknown key" -- sweep "$dir/sweep_key.json" --out "$dir/pts" --slurm
# Without sbatch on the PATH (the tools this script needs stay reachable).
mkdir "$dir/tools"
for t in timeout grep head tail; do ln -s "$(command -v "$t")" "$dir/tools/$t"; done
PATH=$dir/tools bad "sweep --slurm without sbatch" "--slurm: sbatch is not on the PATH (Slurm's client commands; --dry-run prints the script)" \
  -- sweep "$dir/sweep.json" --out "$dir/pts" --slurm
# Into a directory that holds more than a sweep's files: refused before anything is removed.
mkdir "$dir/full" && echo mine > "$dir/full/notes.txt" && mkdir "$dir/full/run0" && echo '{}' > "$dir/full/run0/stats.json"
bad "sweep into a directory with a foreign file" "--out: $dir/full holds notes.txt, which is not a file of a sweep" \
  -- sweep "$dir/sweep.json" --out "$dir/full"
bad "sweep --slurm into a directory with a foreign file" "--out: $dir/full holds notes.txt, which is not a file of a sweep" \
  -- sweep "$dir/sweep.json" --out "$dir/full" --slurm
rm "$dir/full/notes.txt" && echo mine > "$dir/full/run0/notes.txt"
bad "sweep into a directory with a foreign file in run0/" "--out: $dir/full holds run0/notes.txt, which is not a file of a sweep" \
  -- sweep "$dir/sweep.json" --out "$dir/full"
bad "sweep --points 0 over a run0/ with a foreign file" "--out: $dir/full holds run0/notes.txt, which is not a file of a sweep" \
  -- sweep "$dir/sweep.json" --out "$dir/full" --points 0
[ "$(cat "$dir/full/run0/notes.txt")" = mine ] && [ -f "$dir/full/run0/stats.json" ] || bad_case "a refused sweep removed files from $dir/full"
# A run into a directory that holds more than a run's result files: refused, the files stay.
mkdir "$dir/results_dir" && echo mine > "$dir/results_dir/notes.txt" && echo '{}' > "$dir/results_dir/stats.json"
bad "run into a directory with a foreign file" "--out: $dir/results_dir holds notes.txt, which is not a file a run writes: a rerun replaces a directory of one run's results only" \
  -- run "$good" --set view.pixels=4 --out "$dir/results_dir"
bad "run --out ." "--out: . holds " "which is not a file a run writes" -- run "$good" --set view.pixels=4 --out .
[ "$(cat "$dir/results_dir/notes.txt")" = mine ] && [ "$(cat "$dir/results_dir/stats.json")" = '{}' ] ||
  bad_case "a refused run removed files from $dir/results_dir"

# ---------------------------------------------------------------------------------------------
# Paths and text refused at the door; sweeps whose labels could disagree with what runs; a
# directory in use; a refusal that must leave a finished sweep as it was.
nl="$dir/a
b"
bad "run --out with a newline" "--out: a path with a control character (newline, NUL, ...) is refused (got '$dir/a\nb')" \
  -- run "$good" --set view.pixels=4 --out "$nl"
bad "run --out not UTF-8" "--out: must be valid UTF-8 (got '$dir/x"$'\xff'"')" -- run "$good" --set view.pixels=4 --out "$dir/x"$'\xff'
bad "sweep --out with a newline" "--out: a path with a control character (newline, NUL, ...) is refused" -- sweep "$dir/sweep.json" --out "$nl"
bad "sweep --points --out with a newline" "--out: a path with a control character" -- sweep "$dir/sweep.json" --out "$nl" --points 0
bad "sweep --gather --out with a newline" "--out: a path with a control character" -- sweep "$dir/sweep.json" --out "$nl" --gather
bad "sweep --slurm --out with a newline" \
  "--out: a path with a control character (newline, NUL, ...) or invalid UTF-8 cannot go into an sbatch script (got '$dir/a\nb')" \
  -- sweep "$dir/sweep.json" --out "$nl" --slurm --dry-run
bad "--set not UTF-8" "$good: --set name: must be valid UTF-8" -- validate "$good" --set "name="$'\xff'
bad "--set a lone surrogate in quotes" "$good: --set name: is not valid JSON (got \"a\\udc80\")" -- validate "$good" --set 'name="a\udc80"'
bad "--set a list left open" "$good: --set trace.processors: is not valid JSON (got [0,1)" -- validate "$good" --set 'trace.processors=[0,1'
scen sweep_nested '{"sweep": {"sweep": [{"view.pixels": [1, 2]}]}}' "sweep.sweep: a sweep cannot sweep its own sweep"
scen sweep_nested_key '{"sweep": {"sweep.view.pixels": [1, 2]}}' "sweep.sweep.view.pixels: a sweep cannot sweep its own sweep"
scen sweep_label_inside '{"sweep": {"view.pixels": [3], "view": [{"pixels": 5}]}}' \
  "sweep.view.pixels: is inside sweep.view, which sets it too: the row's label would disagree with the run"
# 1e7 spells an integer: taken where an integer is (the control), a fraction still refused.
"$bin" validate "$good" --set view.pixels=8e0 --set dsp.rays_in_flight=2e0 > /dev/null 2>&1 && ok "control: 8e0 is the integer 8" ||
  bad_case "control: view.pixels=8e0 was refused"
scen chip_infinite_price '{"parts": {"chip": {"corner_mm": 100, "pad_pitch_um": 1000}}}' \
  "parts.chip: the keys price a die at infinity: the one-chip design's 472 signal pins pad-limit it to"
scen integer_spelled_fraction '{"view": {"pixels": 8.5e0}}' "view.pixels: must be an integer from"
# A directory in use: another sweep holds its lock, or a Slurm job recorded there has not ended
# (a fake squeue says PENDING); neither sbatch nor the finished sweep there is touched.
mkdir -p "$dir/busy/run0" "$dir/busy/slurm" && echo '{}' > "$dir/busy/run0/stats.json" && echo 'exit 0' > "$dir/busy/run0.status" &&
  echo 'old' > "$dir/busy/sweep.csv" && printf 'job 99\nchunk 1\n' > "$dir/busy/slurm/job"
cp -a "$dir/busy" "$dir/busy.before"
mkdir "$dir/fake"
printf '#!/bin/sh\necho PENDING\necho RUNNING\n' > "$dir/fake/squeue"
printf '#!/bin/sh\ntouch %s/sbatch-ran\necho 100\n' "$dir" > "$dir/fake/sbatch"
chmod +x "$dir/fake/squeue" "$dir/fake/sbatch"
PATH=$dir/fake:$PATH bad "sweep into a directory of a pending Slurm job" \
  "--out: $dir/busy is in use by Slurm job 99 (PENDING 1, RUNNING 1; recorded in $dir/busy/slurm/job): wait until it ends (or scancel 99)" \
  -- sweep "$dir/sweep.json" --out "$dir/busy"
PATH=$dir/fake:$PATH bad "a second submission into a directory of a pending Slurm job" "--out: $dir/busy is in use by Slurm job 99 (PENDING 1" \
  -- sweep "$dir/sweep.json" --out "$dir/busy" --slurm
PATH=$dir/fake:$PATH bad "--points into a directory of another Slurm job" "--out: $dir/busy is in use by Slurm job 99" \
  -- sweep "$dir/sweep.json" --out "$dir/busy" --points 0
[ ! -e "$dir/sbatch-ran" ] || bad_case "sbatch ran for a directory in use"
rm "$dir/busy/slurm/job" "$dir/busy.before/slurm/job"
touch "$dir/busy.before/sweep.lock"  # made by the refused sweep above (empty, never written)
/usr/bin/python3 -c 'import fcntl, os, sys, time
f = open(sys.argv[1], "a"); fcntl.flock(f, fcntl.LOCK_EX); open(sys.argv[2], "w").close(); time.sleep(30)' \
  "$dir/busy/sweep.lock" "$dir/locked" &
locker=$!
for _ in $(seq 250); do [ -e "$dir/locked" ] && break; sleep 0.02; done
bad "sweep into a directory another sweep holds" "--out: $dir/busy is in use by another div2a sweep ($dir/busy/sweep.lock is locked by process $locker of this host)" \
  -- sweep "$dir/sweep.json" --out "$dir/busy"
PATH=$dir/fake:$PATH bad "--slurm into a directory another sweep holds" "--out: $dir/busy is in use by another div2a sweep" \
  -- sweep "$dir/sweep.json" --out "$dir/busy" --slurm
bad "--gather of a directory another sweep holds" "--out: $dir/busy is in use by another div2a sweep" \
  -- sweep "$dir/sweep.json" --out "$dir/busy" --gather
kill "$locker" 2> /dev/null; wait "$locker" 2> /dev/null
# sbatch refusing the job (a bad partition): the finished sweep stays byte for byte.
printf '#!/bin/sh\necho "sbatch: error: invalid partition specified: nope" >&2\nexit 1\n' > "$dir/fake/sbatch"
PATH=$dir/fake:$PATH bad "sbatch refusing a submission over a finished sweep" "--slurm: sbatch refused the job: sbatch: error: invalid partition specified: nope" \
  -- sweep "$dir/sweep.json" --out "$dir/busy" --slurm --sbatch-option=--partition=nope
diff -r "$dir/busy.before" "$dir/busy" > /dev/null && ok "the finished sweep survived the refusals byte for byte" ||
  bad_case "a refusal changed the finished sweep: $(diff -r "$dir/busy.before" "$dir/busy")"

echo "$cases cases"
if [ "$cases" -lt 40 ]; then
  echo "FAIL: only $cases cases ran (at least 40)"
  fail=1
fi
exit $fail
