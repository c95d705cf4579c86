# Sourced by the process tests. dmoc_enter_namespace "$@" re-runs the calling script in a
# private network namespace (exit 77 where there is none), then brings up loopback with a
# multicast route and sets url (udpm, ttl=0), out (a scratch folder) and pids (stopped
# with SIGINT, and out removed, on exit; DMOC_KEEP_OUTPUT=DIR keeps a copy there).
# dmoc_require_namespaces NAME exits 77 unless namespaces can be made here (for the tests
# whose scripts make their own).
dmoc_require_namespaces() {
  if ! unshare -n true 2>/dev/null && ! unshare -rn true 2>/dev/null; then
    echo "$1: network namespaces are not available here; skipped" >&2
    exit 77
  fi
}

dmoc_enter_namespace() {
  if [[ -z "${DMOC_IN_NAMESPACE:-}" ]]; then
    local namespace
    if [[ $(id -u) -eq 0 ]]; then namespace=(unshare -n); else namespace=(unshare -rn); fi
    "${namespace[@]}" true 2>/dev/null || { echo "$0: no network namespaces; skipped" >&2; exit 77; }
    DMOC_IN_NAMESPACE=1 exec "${namespace[@]}" "$0" "$@"
  fi
  ip link set lo up
  ip link set lo multicast on
  ip route add 239.0.0.0/8 dev lo
  url="udpm://239.255.76.67:7667?ttl=0"
  out=$(mktemp -d /tmp/dmoc-test.XXXXXX)
  pids=()
  trap dmoc_cleanup EXIT
}

dmoc_cleanup() {
  for pid in "${pids[@]}"; do kill -INT "$pid" 2>/dev/null || true; done
  wait 2>/dev/null || true
  if [[ -n "${DMOC_KEEP_OUTPUT:-}" ]]; then mkdir -p "$DMOC_KEEP_OUTPUT" && cp -r "$out"/. "$DMOC_KEEP_OUTPUT"/; fi
  rm -rf "$out"
}
