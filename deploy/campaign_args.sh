# The options every deploy/*_campaign.sh takes, sourced with its arguments after it set `name`,
# `help_to` (the last line of its usage comment), `bin` and the defaults of out and seeds; a
# script with a table-only mode sets no_run_ok=1, one with options of its own defines
# campaign_extra OPTION VALUE (status 0: taken, with its value).
jobs=${jobs:-2} modes=${modes:-"safe paper"} fly=1
while [ $# -gt 0 ]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --jobs) jobs="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --modes) modes="$2"; shift 2 ;;
    --no-run) [ "${no_run_ok:-0}" -eq 1 ] || { echo "$name: unknown option $1" >&2; exit 2; }; fly=0; shift ;;
    -h|--help) sed -n "2,${help_to}p" "$0"; exit 0 ;;
    *)
      if declare -F campaign_extra >/dev/null && [ $# -ge 2 ] && campaign_extra "$1" "$2"; then
        shift 2
      else
        echo "$name: unknown option $1" >&2; exit 2
      fi ;;
  esac
done
[ -x "$bin/skein-sweep" ] || { echo "$name: $bin/skein-sweep missing (run deploy/setup.sh)" >&2; exit 2; }
