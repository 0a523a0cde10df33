# Sourced by the bench scripts. fastest <out file> <command...>: runs the command RUNS
# times (default 3), its stdout into <out file>, and prints the smallest wall time in
# seconds, to keep other load on the machine out of the figure.
fastest() {
  local out="$1" best="" start end
  shift
  for ((i = 0; i < ${RUNS:-3}; i++)); do
    start="$(date +%s.%N)"
    "$@" >"$out"
    end="$(date +%s.%N)"
    best="$(awk -v a="$start" -v b="$end" -v best="$best" 'BEGIN { t = b - a; if (best == "" || t < best) best = t; printf "%.3f", best }')"
  done
  echo "$best"
}
