# A stand-in for python:3.11-slim built from the Debian mirror (docker/engine.sh), for
# local image tests where no public registry is reachable. Never publish it.
FROM flexsph-local/debian:bookworm
RUN apt-get update \
    && DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends \
       python3 python3-venv ca-certificates \
    && rm -rf /var/lib/apt/lists/*
# the machine's extra CA certificates: without them pip finds no package behind its proxy
COPY ca/ /usr/local/share/ca-certificates/
RUN update-ca-certificates >/dev/null && python3 -m venv /opt/python
ENV PATH=/opt/python/bin:$PATH PIP_CERT=/etc/ssl/certs/ca-certificates.crt
