# syntax=docker/dockerfile:1
# The trustaware collector in a container: built with the Rust image, run on Debian slim as an
# unprivileged user, the database on a volume (/var/lib/trustaware). The site it serves (the
# release zip, unpacked) is mounted at /srv/trustaware/web; without it the API alone is served.
# Build from the repository's top directory:
#   docker build -f scripts/deploy/Dockerfile -t trustaware .
# compose.yaml beside this file runs it behind Caddy. docs/deploy.md.

FROM rust:1.89-slim-bookworm AS build
WORKDIR /src
# The workspace only (crate/bench is a workspace of its own, not needed here).
COPY Cargo.toml Cargo.lock ./
COPY crate crate
COPY tests tests
RUN cargo build --release --locked --bin trustaware

FROM debian:bookworm-slim
RUN groupadd --system --gid 10001 trustaware \
 && useradd --system --uid 10001 --gid 10001 --no-create-home --shell /usr/sbin/nologin trustaware \
 && mkdir -p /var/lib/trustaware /srv/trustaware/web /etc/trustaware \
 && chown trustaware:trustaware /var/lib/trustaware \
 && chmod 0700 /var/lib/trustaware
COPY --from=build /src/target/release/trustaware /usr/local/bin/trustaware
USER 10001:10001
VOLUME ["/var/lib/trustaware"]
EXPOSE 8080
# Listening on all of the container's addresses: publish the port only to the proxy (compose.yaml).
ENTRYPOINT ["/usr/local/bin/trustaware", "serve", "--addr", "0.0.0.0:8080", \
            "--db", "/var/lib/trustaware/trustaware.sqlite", "--web", "/srv/trustaware/web"]
# More flags (the study file, the token file, the proxy's header) come from `docker run ... FLAGS`
# or compose's `command`.
CMD []
