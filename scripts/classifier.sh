#!/usr/bin/env bash
# The classifier of SUMO drivers (issue 9): how well the adaptive ego's final P0 tells the
# bundled `aggressive` drivers from the `cautious` ones, with a 95 % interval, per density
# (800, 1200, 1600 veh/h/lane) and per `flow.aggressive_share` (0.2, 0.5, 0.8 at 1200), for
# the paper's update and the options of `core.belief`. Raw records go to out/classifier/, the
# summary (`classifier.md`) and one `lanegame report` per density and rule (roc.png,
# tables.md, summary.json) to results/classifier/. Resumable: run it again after an
# interruption and only missing runs are done.
#
#   SEEDS   seeds per density (default 150 at 800, 90 at 1200, 60 at 1600: about 500 scored
#           neighbours each, from 69, 117 and 174 per 20 seeds of the paper rule);
#           SEEDS_800, SEEDS_1200, SEEDS_1600 set one density's
#   SHARE_SEEDS  seeds per aggressive_share (default 40)
#   JOBS    runs at once (default: lanegame's, the number of cores)
#   RULES   space-separated names of the rules below to run (default: all; "" for none)
#   PAYOFF_RULES  rules whose runs are repeated with robust, same seeds and settings, for
#           adaptive against robust (a report per density: payoff-<rule>-<density>/;
#           default: rss rss-outlier)
#   PAPER_SUMO_RULES  rules run on the paper scene in SUMO, adaptive and robust, with each
#           bundled type for the humans (`sumo.human_type`), PAPER_SUMO_SEEDS seeds each
#           (default: "paper rss rss-prior1 rss-outlier", 30): a report per rule, paper-sumo-<rule>/
#   NOFALLBACK_SEEDS  seeds of adaptive and robust with the rss settings and without the
#           nominal fallback (core.safety.nominal_fallback = false) at 1200 (default 200; 0:
#           none): a report, payoff-rss-nofallback-1200/
#   HALVINGS  the halvings of the boxes before the nominal fallback
#           (core.safety.fallback_halvings) in a run of adaptive and robust with the rss
#           settings at each density, same seeds as rss (default 3; 0: none): a report per
#           density, payoff-rss-halvings-<density>/
#   PRIORS  space-separated newcomer priors (core.belief.prior_p0) for the rss rule,
#           adaptive and robust on its seeds at each density (default: 0.9; "" for none):
#           rss-prior<p>-<density>/, a report each, payoff-rss-prior<p>-<density>/
#   LATERAL  the driver-level box across the road only for neighbours that signal or move
#           sideways (core.disturbance.driver_lateral = signalled; default "signalled", ""
#           for none): adaptive and robust with the rss settings on its seeds at each
#           density, rss-signalled-<density>[-robust]/ and a report each,
#           payoff-rss-signalled-<density>/; adaptive with the belief held near its prior
#           (noise 10) at 800 and 1200, rss-signalled-unclassified-<density>/; and the
#           ablation the other way, no driver-level box across the road (driver_y_m = 0),
#           adaptive and robust at 1200: payoff-rss-nolateral-1200/
#   HELDOUT_LATERAL  1 (default): adaptive and robust with the signalled driver box on the
#           held-out seeds at 1200, heldout-rss-signalled-1200[-robust]/; 0: none
#   (at the end) payoff.md: adaptive against robust paired by seed, for every pair above
#   HELDOUT  1 (default): rss and rss-outlier also on seeds 1000 on, as many as at each
#           density above, runs not looked at when the rules were chosen, in
#           heldout-<rule>-<density>/ (a sweep file there lists the seeds); 0: none
#   ABLATIONS  space-separated ablations of the rss and rss-outlier rules, each one setting changed,
#           at 1200 veh/h/lane (default: all of those below; "" for none)
#   ABLATION_SEEDS  seeds per ablation (default 100)
#   TRACE   seeds whose runs keep traces and the per-comparison log: "some" (0-4, the
#           default) or "all" (about 0.8 MB per run; the AUC over the follower in the ego's
#           new lane needs the log)
#   LANEGAME  a frozen binary to use instead of building
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
[ -n "${LANEGAME:-}" ] || cargo build --release --quiet
L="${LANEGAME:-target/release/lanegame}"
seeds_for() { # seeds_for <density>
  case "$1" in 800) echo "${SEEDS_800:-${SEEDS:-150}}" ;; 1200) echo "${SEEDS_1200:-${SEEDS:-90}}" ;; *) echo "${SEEDS_1600:-${SEEDS:-60}}" ;; esac
}
SHARE_SEEDS="${SHARE_SEEDS:-40}"
jobs=()
[ -z "${JOBS:-}" ] || jobs=(--jobs "$JOBS")
raw=out/classifier
out=results/classifier
mkdir -p "$out"

# Each rule: its name and its `--grid` settings (one value each: a fixed setting).
declare -A RULE=(
  [paper]=""
  [share]="--grid core.belief.update=share"
  [likelihood]="--grid core.belief.update=likelihood --grid core.belief.distance=longitudinal --grid core.belief.noise=0.05"
  # The levels' meaning in SUMO (results/README.md, "The classifier"): the ego announces its
  # lane change to SUMO's model, level-0 drivers take the others to keep their speed, and
  # the likelihood rule on accelerations.
  [levels]="--grid sumo.announce_lane_change=true --grid core.prediction.level0_others=constant_speed --grid core.belief.update=likelihood --grid core.belief.distance=longitudinal --grid core.belief.noise=0.05"
  # `levels`, and a level-1 plan keeps the safe distance ahead (so a cautious driver makes
  # room for a car it expects to cut in, and does not follow closely); the likelihood with
  # the observation noise measured where the levels agree (0.2), an uninformative prior
  # and no clamp short of certainty (results/README.md, "The classifier").
  [rss]="--grid sumo.announce_lane_change=true --grid core.prediction.level0_others=constant_speed --grid core.prediction.safe_distance_ahead=level1 --grid core.belief.update=likelihood --grid core.belief.distance=longitudinal --grid core.belief.noise=0.2 --grid core.belief.p_min=1e-6 --grid core.belief.prior_p0=0.5"
)
# rss with the paper's prior, for the paper scene (the prior's share of adaptive's gain there).
RULE[rss-prior1]="${RULE[rss]/core.belief.prior_p0=0.5/core.belief.prior_p0=1}"
# rss with the observation model fitted, without the labels, to the residuals where the two
# levels agree in the rss runs (classifier.md, "Observation residuals"): a half-normal of
# width 0.13 and a share 0.03 that neither level explains (core.belief.outlier), so that no
# one comparison decides a driver.
RULE[rss-outlier]="${RULE[rss]/core.belief.noise=0.2/core.belief.noise=0.13} --grid core.belief.outlier=0.03"
RULES="${RULES-paper share likelihood levels rss rss-outlier}"
# Ablations of rss: the setting it changes, as "<old> <new>" in the rule's settings.
declare -A ABLATION=(
  [no-announce]="sumo.announce_lane_change=true sumo.announce_lane_change=false"
  [frozen]="core.prediction.level0_others=constant_speed core.prediction.level0_others=frozen"
  [no-gaps]="core.prediction.safe_distance_ahead=level1 core.prediction.safe_distance_ahead=none"
  [gaps-both]="core.prediction.safe_distance_ahead=level1 core.prediction.safe_distance_ahead=both"
  [noise]="core.belief.noise=0.2 core.belief.noise=0.05"
  [prior1]="core.belief.prior_p0=0.5 core.belief.prior_p0=1"
  [gaussian]="core.belief.outlier=0.03 core.belief.outlier=0"
)
# The rule an ablation changes (default rss).
declare -A ABLATED=([gaussian]=rss-outlier)
ABLATIONS="${ABLATIONS-no-announce frozen no-gaps gaps-both noise prior1 gaussian}"
ABLATION_SEEDS="${ABLATION_SEEDS:-100}"
PAYOFF_RULES="${PAYOFF_RULES:-rss rss-outlier}"

sweep() { # sweep <folder> <strategy> <seeds> <grid...>
  local to="$1" strategy="$2" seeds="$3" traced=0,1,2,3,4
  shift 3
  # Traced seeds' records carry the per-comparison log.
  [ "${TRACE:-some}" != all ] || traced="$(seq -s, 0 $((seeds - 1)))"
  "$L" sweep --scenario sumo_nets/scenarios/flow.toml --strategies "$strategy" --seeds "$seeds" \
    --trace-seeds "$traced" "${jobs[@]}" "$@" --out "$to" > /dev/null
}

for rule in $RULES; do
  # shellcheck disable=SC2086 # the rule's settings are separate words
  for d in 800 1200 1600; do
    sweep "$raw/$rule-$d" adaptive "$(seeds_for $d)" --grid flow.density_veh_h_lane=$d ${RULE[$rule]}
    rm -rf "$out/$rule-$d"
    "$L" report "$raw/$rule-$d/runs" --out "$out/$rule-$d" > /dev/null
    if [[ " $PAYOFF_RULES " == *" $rule "* ]]; then
      sweep "$raw/$rule-$d-robust" robust "$(seeds_for $d)" --grid flow.density_veh_h_lane=$d ${RULE[$rule]}
      rm -rf "$out/payoff-$rule-$d"
      "$L" report "$raw/$rule-$d/runs" "$raw/$rule-$d-robust/runs" --out "$out/payoff-$rule-$d" > /dev/null
    fi
  done
  for share in 0.2 0.8; do # 0.5, the flow's default, is the 1200 row above
    sweep "$raw/$rule-share$share" adaptive "$SHARE_SEEDS" --grid flow.density_veh_h_lane=1200 --grid flow.aggressive_share=$share ${RULE[$rule]}
  done
done
for ablation in $ABLATIONS; do
  read -r old new <<< "${ABLATION[$ablation]}"
  base="${ABLATED[$ablation]:-rss}"
  # shellcheck disable=SC2086 # the rule's settings are separate words
  sweep "$raw/$base-$ablation-1200" adaptive "$ABLATION_SEEDS" --grid flow.density_veh_h_lane=1200 ${RULE[$base]/$old/$new}
done
for rule in ${PAPER_SUMO_RULES-paper rss rss-prior1 rss-outlier}; do
  # shellcheck disable=SC2086 # the rule's settings are separate words
  "$L" sweep --scenario sumo_nets/scenarios/paper-sumo.toml --strategies adaptive,robust --seeds "${PAPER_SUMO_SEEDS:-30}" \
    --grid sumo.human_type=aggressive,cautious ${RULE[$rule]} "${jobs[@]}" --out "$raw/paper-sumo-$rule" > /dev/null
  rm -rf "$out/paper-sumo-$rule"
  "$L" report "$raw/paper-sumo-$rule/runs" --out "$out/paper-sumo-$rule" > /dev/null
done
if [ "${NOFALLBACK_SEEDS:-200}" -gt 0 ]; then
  # shellcheck disable=SC2086 # the rule's settings are separate words
  "$L" sweep --scenario sumo_nets/scenarios/flow.toml --strategies robust,adaptive --seeds "${NOFALLBACK_SEEDS:-200}" \
    --grid flow.density_veh_h_lane=1200 ${RULE[rss]} --grid core.safety.nominal_fallback=false "${jobs[@]}" --out "$raw/rss-nofallback-1200" > /dev/null
  rm -rf "$out/payoff-rss-nofallback-1200"
  "$L" report "$raw/rss-nofallback-1200/runs" --out "$out/payoff-rss-nofallback-1200" > /dev/null
fi
if [ "${HALVINGS:-3}" -gt 0 ]; then
  for d in 800 1200 1600; do
    # shellcheck disable=SC2086 # the rule's settings are separate words
    sweep "$raw/rss-halvings-$d" adaptive,robust "$(seeds_for $d)" --grid flow.density_veh_h_lane=$d ${RULE[rss]} --grid core.safety.fallback_halvings="${HALVINGS:-3}"
    rm -rf "$out/payoff-rss-halvings-$d"
    "$L" report "$raw/rss-halvings-$d/runs" --out "$out/payoff-rss-halvings-$d" > /dev/null
  done
fi
for prior in ${PRIORS-0.9}; do
  for d in 800 1200 1600; do
    for strategy in adaptive robust; do
      # shellcheck disable=SC2086 # the rule's settings are separate words
      sweep "$raw/rss-prior$prior-$d$([ $strategy = adaptive ] || echo -robust)" $strategy "$(seeds_for $d)" --grid flow.density_veh_h_lane=$d ${RULE[rss]/core.belief.prior_p0=0.5/core.belief.prior_p0=$prior}
    done
    rm -rf "$out/payoff-rss-prior$prior-$d"
    "$L" report "$raw/rss-prior$prior-$d/runs" "$raw/rss-prior$prior-$d-robust/runs" --out "$out/payoff-rss-prior$prior-$d" > /dev/null
  done
done
# The driver-level box across the road only for neighbours whose turn signal is on
# (core.disturbance.driver_lateral): adaptive and robust on rss's seeds at each density, and
# at 1200 its ablation the other way, no driver-level box across the road for anyone.
for lateral in ${LATERAL-signalled}; do
  for d in 800 1200 1600; do
    for strategy in adaptive robust; do
      # shellcheck disable=SC2086 # the rule's settings are separate words
      sweep "$raw/rss-$lateral-$d$([ $strategy = adaptive ] || echo -robust)" $strategy "$(seeds_for $d)" --grid flow.density_veh_h_lane=$d ${RULE[rss]} --grid core.disturbance.driver_lateral=$lateral
    done
    rm -rf "$out/payoff-rss-$lateral-$d"
    "$L" report "$raw/rss-$lateral-$d/runs" "$raw/rss-$lateral-$d-robust/runs" --out "$out/payoff-rss-$lateral-$d" > /dev/null
  done
  # Adaptive with the belief all but held at its prior (noise 10: one comparison moves the
  # log-odds by at most 0.005), so that its boxes are half of W_d for every driver: what
  # adaptive gains over robust without telling the drivers apart.
  for d in 800 1200; do
    # shellcheck disable=SC2086 # the rule's settings are separate words
    sweep "$raw/rss-$lateral-unclassified-$d" adaptive "$(seeds_for $d)" --grid flow.density_veh_h_lane=$d ${RULE[rss]/core.belief.noise=0.2/core.belief.noise=10} --grid core.disturbance.driver_lateral=$lateral
  done
  # shellcheck disable=SC2086 # the rule's settings are separate words
  sweep "$raw/rss-nolateral-1200" adaptive,robust "$(seeds_for 1200)" --grid flow.density_veh_h_lane=1200 ${RULE[rss]} --grid core.disturbance.driver_y_m=0
  rm -rf "$out/payoff-rss-nolateral-1200"
  "$L" report "$raw/rss-nolateral-1200/runs" --out "$out/payoff-rss-nolateral-1200" > /dev/null
done
# Held-out seeds: a sweep file, as the command line takes a count of seeds from 0.
toml_grid() { # the rule's `--grid field=value` words as TOML lines
  local word
  for word in "$@"; do
    [ "$word" != --grid ] || continue
    local field="${word%%=*}" value="${word#*=}"
    [[ "$value" =~ ^(true|false|-?[0-9.e+-]+)$ ]] || value="\"$value\""
    echo "\"$field\" = [$value]"
  done
}
heldout() { # heldout <folder> <strategy> <density> <grid...>: seeds 1000 on, as many as at the density
  local to="$1" strategy="$2" d="$3"
  shift 3
  mkdir -p "$to"
  { echo "scenario = \"$root/sumo_nets/scenarios/flow.toml\""; echo 'backend = "sumo"'; echo "strategies = [\"$strategy\"]"
    echo "seeds = [$(seq -s, 1000 $((999 + $(seeds_for "$d"))))]"; echo '[grid]'; echo "\"flow.density_veh_h_lane\" = [$d]"; toml_grid "$@"; } > "$to/sweep.toml"
  "$L" sweep "$to/sweep.toml" "${jobs[@]}" --out "$to" > /dev/null
}
if [ "${HELDOUT:-1}" = 1 ]; then
  for d in 800 1200 1600; do
    for rule in rss rss-outlier; do
      # shellcheck disable=SC2086 # the rule's settings are separate words
      heldout "$raw/heldout-$rule-$d" adaptive "$d" ${RULE[$rule]}
    done
  done
fi
# The signalled driver box on held-out seeds at 1200, adaptive and robust.
if [ "${HELDOUT_LATERAL:-1}" = 1 ]; then
  for strategy in adaptive robust; do
    # shellcheck disable=SC2086 # the rule's settings are separate words
    heldout "$raw/heldout-rss-signalled-1200$([ $strategy = adaptive ] || echo -robust)" $strategy 1200 ${RULE[rss]} --grid core.disturbance.driver_lateral=signalled
  done
fi
# The summary covers every rule whose records are in out/classifier/, run now or before.
specs=()
for rule in paper share likelihood levels rss rss-outlier; do
  for d in 800 1200 1600; do
    [ ! -d "$raw/$rule-$d/runs" ] || specs+=("$raw/$rule-$d/runs:$rule, $d veh/h/lane")
  done
  for share in 0.2 0.8; do
    [ ! -d "$raw/$rule-share$share/runs" ] || specs+=("$raw/$rule-share$share/runs:$rule, 1200, aggressive_share $share")
  done
done
for ablation in no-announce frozen no-gaps gaps-both noise prior1 gaussian; do
  base="${ABLATED[$ablation]:-rss}"
  [ ! -d "$raw/$base-$ablation-1200/runs" ] || specs+=("$raw/$base-$ablation-1200/runs:$base ablation: ${ABLATION[$ablation]#* }, 1200")
done
for d in 800 1200 1600; do
  for dir in "$raw"/rss-prior0.*-"$d"; do # the PRIORS runs (rss-prior1-1200 is an ablation)
    [ ! -d "$dir/runs" ] || { prior="${dir##*/rss-prior}"; specs+=("$dir/runs:rss with prior_p0 = ${prior%-"$d"}, $d"); }
  done
done
for d in 800 1200 1600; do
  for dir in "$raw"/rss-signalled-"$d"; do
    [ ! -d "$dir/runs" ] || specs+=("$dir/runs:rss with driver_lateral = signalled, $d")
  done
done
for d in 800 1200 1600; do
  for rule in rss rss-outlier; do
    [ -d "$raw/heldout-$rule-$d/runs" ] || continue
    specs+=("$raw/heldout-$rule-$d/runs:$rule, $d, held-out seeds 1000 on")
    [ ! -d "$raw/$rule-$d/runs" ] || specs+=("$raw/$rule-$d/runs,$raw/heldout-$rule-$d/runs:$rule, $d, both seed sets")
  done
done
python3 scripts/lib/classifier.py "$out/classifier.md" "${specs[@]}"
# Adaptive against robust, paired by seed, for every pair of runs above.
pairs=()
pair() { # pair <adaptive folder> <robust folder> <label> [<the second folder's strategy>]
  [ ! -d "$1/runs" ] || [ ! -d "$2/runs" ] || pairs+=("$1/runs|$2/runs${4:+@$4}:$3")
}
for d in 800 1200 1600; do
  for rule in rss rss-outlier; do pair "$raw/$rule-$d" "$raw/$rule-$d-robust" "$rule, $d"; done
  pair "$raw/rss-halvings-$d" "$raw/rss-halvings-$d" "rss with fallback_halvings = 3, $d"
  for dir in "$raw"/rss-prior0.*-"$d"; do
    prior="${dir##*/rss-prior}"
    pair "$dir" "$dir-robust" "rss with prior_p0 = ${prior%-"$d"}, $d"
  done
  pair "$raw/rss-signalled-$d" "$raw/rss-signalled-$d-robust" "rss with driver_lateral = signalled, $d"
  pair "$raw/rss-signalled-unclassified-$d" "$raw/rss-signalled-$d-robust" "rss with driver_lateral = signalled, adaptive unclassified (noise 10) / robust, $d"
  pair "$raw/rss-signalled-$d" "$raw/rss-signalled-unclassified-$d" "rss with driver_lateral = signalled, adaptive / adaptive unclassified (noise 10), $d" adaptive
done
pair "$raw/heldout-rss-signalled-1200" "$raw/heldout-rss-signalled-1200-robust" "rss with driver_lateral = signalled, 1200, held-out seeds 1000 on"
pair "$raw/rss-nofallback-1200" "$raw/rss-nofallback-1200" "rss without the nominal fallback, 1200"
pair "$raw/rss-nolateral-1200" "$raw/rss-nolateral-1200" "rss with driver_y_m = 0, 1200"
python3 scripts/lib/payoff.py "$out/payoff.md" "${pairs[@]}"
