# shoal in a container (issue 16; docs/deploy.md, "Containers"): Debian bookworm, the packages
# `deploy/shoal setup` installs, and the build inside. `shoal compose` writes services that use
# this image (shoal:bookworm) with the run folder and the scenario mounted at their own paths:
#   docker build -f deploy/Dockerfile -t shoal:bookworm .
# or let `docker-compose up` build it from the file `shoal compose` wrote.
FROM debian:bookworm

# The set-up installs what is missing (as root here) and builds into SHOAL_BUILD_DIR.
ENV SHOAL_BUILD_DIR=/opt/shoal/build \
    SHOAL_SOURCE_DIR=/opt/shoal/src \
    DEBIAN_FRONTEND=noninteractive
COPY . /opt/shoal/src
RUN /opt/shoal/src/deploy/shoal setup && rm -rf /var/lib/apt/lists/*

# The compose services name the binaries (shoal-physics, shoal-vehicle, ...) without a path.
ENV PATH=/opt/shoal/build/bin:$PATH
WORKDIR /opt/shoal/src
CMD ["shoal", "--help"]
