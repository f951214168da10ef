#!/usr/bin/env bash
# A throw-away PostgreSQL cluster for tests and benchmarks, on a free port of
# 127.0.0.1, in a temporary folder owned by the `postgres` user (initdb refuses
# to run as root; as another user it runs as that user).
#
#   pg_cluster.sh start STATE_DIR   initdb + start; writes STATE_DIR/uri (the
#                                   superuser URI of database `postgres`) and
#                                   prints it
#   pg_cluster.sh stop STATE_DIR    stops the cluster and removes its folder
#   pg_cluster.sh restart STATE_DIR [MODE]   pg_ctl restart -m MODE (fast)
#
# Durability: fsync is off (the data only has to survive the processes, not
# the machine); synchronous_commit stays on, so a commit that returned is on
# the server's disk cache and survives a crash or restart of PostgreSQL.
set -euo pipefail

cmd=${1:?usage: pg_cluster.sh start|stop|restart STATE_DIR}
state=${2:?usage: pg_cluster.sh start|stop|restart STATE_DIR}
bin=$(pg_config --bindir)

as_owner() {
  if [[ $(id -u) == 0 ]]; then runuser -u postgres -- "$@"; else "$@"; fi
}

case "$cmd" in
  start)
    mkdir -p "$state"
    dir=$(mktemp -d "${TMPDIR:-/tmp}/shearfoil-pg-XXXXXX")
    chmod 755 "$dir"
    [[ $(id -u) == 0 ]] && chown postgres "$dir"
    port=$(python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
    as_owner "$bin/initdb" -D "$dir/data" -A trust -U shearfoil --no-sync >"$dir/initdb.log" 2>&1 ||
      { cat "$dir/initdb.log" >&2; exit 1; }
    as_owner "$bin/pg_ctl" -D "$dir/data" -w -t 60 -l "$dir/log" \
      -o "-p $port -k $dir -c listen_addresses=127.0.0.1 -c fsync=off -c full_page_writes=off -c max_connections=400 -c shared_buffers=64MB" \
      start >/dev/null || { cat "$dir/log" >&2; exit 1; }
    echo "$dir" >"$state/dir"
    echo "postgresql://shearfoil@127.0.0.1:$port/postgres" >"$state/uri"
    cat "$state/uri"
    ;;
  stop)
    [[ -f "$state/dir" ]] || exit 0
    dir=$(cat "$state/dir")
    as_owner "$bin/pg_ctl" -D "$dir/data" -m immediate -w stop >/dev/null 2>&1 || true
    rm -rf "$dir" "$state/dir" "$state/uri"
    ;;
  restart)
    dir=$(cat "$state/dir")
    as_owner "$bin/pg_ctl" -D "$dir/data" -m "${3:-fast}" -w -t 60 restart >/dev/null
    ;;
  *)
    echo "pg_cluster.sh: unknown command $cmd" >&2; exit 2 ;;
esac
