#!/usr/bin/env bash
# Builds the image from a clean clone of the committed HEAD and runs the README's two commands in it:
#   bash docker/check.sh            # as root: installs docker.io and starts dockerd if none runs (not executable:
#                                   # catkin_lint wants every executable installed)
# The base image: `debian:bookworm` if it is there or can be pulled; where no registry is reachable, a
# debootstrap bookworm minbase root imported with `docker import` (debootstrap reads Debian's package archive,
# which this machine reaches; the root is kept as a tarball, DR_DOCKER_ROOT, default /tmp/dr_docker_root.tar).
# FlightGoggles' AlphaPilot data is mounted at /data (DR_ALPHAPILOT_DATA, default ../shared/alphapilot).
# Exit status 0 only if the image builds, the test command passes and the race completes. Logs in
# ${DR_DOCKER_LOGS:-/tmp/dr_docker}/.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
data=${DR_ALPHAPILOT_DATA:-$(cd "$root/.." && pwd)/shared/alphapilot}
logs=${DR_DOCKER_LOGS:-/tmp/dr_docker}
tarball=${DR_DOCKER_ROOT:-/tmp/dr_docker_root.tar}
image=drone_racing:check
mkdir -p "$logs"
say() { echo "[docker/check] $*"; }
[ -d "$data" ] || { say "no AlphaPilot data at $data (set DR_ALPHAPILOT_DATA)"; exit 2; }
if ! docker info > /dev/null 2>&1; then
  [ "$(id -u)" -eq 0 ] || { say "no Docker engine answers, and installing one needs root"; exit 2; }
  if ! command -v dockerd > /dev/null; then
    say "installing docker.io (Debian's package)"
    DEBIAN_FRONTEND=noninteractive apt-get install -y -q docker.io > "$logs/apt.log" 2>&1 || { say "apt-get failed: $logs/apt.log"; exit 1; }
  fi
  say "starting dockerd (log: $logs/dockerd.log)"
  (dockerd > "$logs/dockerd.log" 2>&1 &)
  for _ in $(seq 1 60); do docker info > /dev/null 2>&1 && break; sleep 1; done
  docker info > /dev/null 2>&1 || { say "dockerd did not come up: $logs/dockerd.log"; exit 1; }
fi
if ! docker image inspect debian:bookworm > /dev/null 2>&1; then
  if timeout 60 docker pull debian:bookworm > "$logs/pull.log" 2>&1; then
    say "pulled debian:bookworm"
  else
    say "no registry reachable ($(tail -n1 "$logs/pull.log")): importing a debootstrap bookworm root"
    if [ ! -s "$tarball" ]; then
      command -v debootstrap > /dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -q debootstrap > /dev/null
      mirror=$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
      [ -n "$mirror" ] || mirror=http://deb.debian.org/debian
      tmp=$(mktemp -d)
      debootstrap --variant=minbase bookworm "$tmp" "$mirror" > "$logs/debootstrap.log" 2>&1 ||
        { say "debootstrap failed: $logs/debootstrap.log"; exit 1; }
      tar -C "$tmp" -cf "$tarball" . && rm -rf --one-file-system "$tmp"
    fi
    docker import "$tarball" debian:bookworm > /dev/null || { say "docker import failed"; exit 1; }
  fi
fi
clone=$(mktemp -d)
trap 'rm -rf "$clone"' EXIT
git clone -q "$root" "$clone/drone_racing"
say "docker build from a clean clone of $(git -C "$root" rev-parse --short HEAD) (log: $logs/build.log)"
start=$(date +%s)
if ! docker build -f "$clone/drone_racing/docker/Dockerfile" -t "$image" "$clone/drone_racing" > "$logs/build.log" 2>&1; then
  tail -n 30 "$logs/build.log"; say "docker build FAILED after $(( $(date +%s) - start )) s"; exit 1
fi
say "built $image in $(( $(date +%s) - start )) s"
rc=0
for cmd in "./scripts/test.sh" "./scripts/race.sh"; do
  name=$(basename "$cmd" .sh)
  start=$(date +%s)
  # As the image's users run it: no extra capabilities (--privileged is refused in some sandboxes, this one
  # included), no CI=true (the sanitizer stage runs in the bare-root check, ../shared/tools/fresh_check.sh).
  # The test results (rostest XML, the nodes' output of a failed test) are copied out to $logs/$name/.
  rm -rf "$logs/$name" && mkdir -p "$logs/$name"
  docker run --rm -v "$data:/data:ro" -v "$logs/$name:/out" "$image" \
    bash -c "$cmd; r=\$?; cp -r .ws/build/test_results /out/ 2>/dev/null; exit \$r" > "$logs/$name.log" 2>&1
  r=$?
  say "$cmd in the image: exit $r after $(( $(date +%s) - start )) s; test results in $logs/$name; its last lines ($logs/$name.log):"
  tail -n 3 "$logs/$name.log" | sed 's/^/    /'
  [ $r -eq 0 ] || rc=1
done
[ $rc -eq 0 ] && say "passed" || say "FAILED"
exit $rc
