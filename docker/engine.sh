#!/usr/bin/env bash
# Make a Docker engine and the image's base available for `make test-docker`, then print the
# base to build on (a line BASE=...). Installs Debian's docker.io where no docker is found
# and starts dockerd where none answers. Where the public base (python:3.11-slim) cannot be
# pulled (no registry reachable), builds a stand-in from the configured Debian mirror with
# debootstrap: for local tests only, never to publish. Exit 3: no engine or base can be had
# here.
set -euo pipefail
BASE_PUBLIC="python:3.11-slim"
BASE_LOCAL="flexsph-local/python:3.11-slim"
SUDO=""
if [ "$(id -u)" != 0 ]; then SUDO="sudo"; fi
apt_install() {
    { $SUDO apt-get update -q >/dev/null &&
      DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "$@" >/dev/null; }
}
if ! command -v docker >/dev/null 2>&1; then
    apt_install docker.io || { echo "no Docker engine: docker.io could not be installed" >&2; exit 3; }
fi
if ! docker info >/dev/null 2>&1; then
    command -v dockerd >/dev/null 2>&1 || { echo "no dockerd here" >&2; exit 3; }
    ($SUDO dockerd >/tmp/flexsph-dockerd.log 2>&1 &)
    for _ in $(seq 60); do docker info >/dev/null 2>&1 && break; sleep 1; done
    docker info >/dev/null 2>&1 || { echo "dockerd did not start (see /tmp/flexsph-dockerd.log)" >&2; exit 3; }
fi
if docker image inspect "$BASE_PUBLIC" >/dev/null 2>&1 || timeout 60 docker pull -q "$BASE_PUBLIC" >/dev/null 2>&1; then
    echo "BASE=$BASE_PUBLIC"
    exit 0
fi
make_local_base() {
    command -v debootstrap >/dev/null 2>&1 || apt_install debootstrap
    mirror=$(awk '/^URIs:/{print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
    mirror=${mirror:-http://deb.debian.org/debian}
    root=$(mktemp -d)
    $SUDO debootstrap --variant=minbase bookworm "$root" "$mirror" >/dev/null
    $SUDO tar -C "$root" --numeric-owner -c . | docker import - flexsph-local/debian:bookworm >/dev/null
    $SUDO rm -rf "$root"
    ctx=$(mktemp -d)
    mkdir -p "$ctx/ca"
    cp /usr/local/share/ca-certificates/*.crt "$ctx/ca/" 2>/dev/null || true
    cp "$(dirname "$0")/local-base.Dockerfile" "$ctx/Dockerfile"
    docker build -q -t "$BASE_LOCAL" "$ctx" >/dev/null
    rm -rf "$ctx"
}
if ! docker image inspect "$BASE_LOCAL" >/dev/null 2>&1; then
    (set -e; make_local_base) || { echo "no base image: $BASE_PUBLIC cannot be pulled and no stand-in could be built" >&2; exit 3; }
fi
echo "BASE=$BASE_LOCAL"
