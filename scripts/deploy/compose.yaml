# The collector (scripts/deploy/Dockerfile) behind Caddy (scripts/deploy/Caddyfile), with the
# database and Caddy's certificates on volumes. docs/deploy.md. Beside this file put:
#   site/         the release zip unpacked (trustaware-web-VERSION/), served by the collector
#   study.json    the collector's study file (the completion code; docs/collector.md)
#   admin-token   the admin token, one line of at least 16 characters, readable by the
#                 container's user only (chown 10001 admin-token; chmod 0400 admin-token)
# (git ignores those three here), then: TRUSTAWARE_SITE=study.example.org docker compose up -d --build
name: trustaware
services:
  collector:
    build:
      context: ../..
      dockerfile: scripts/deploy/Dockerfile
    command:
      - --study=/etc/trustaware/study.json
      - --admin-token-file=/run/secrets/admin-token
      - --client-ip-header=X-Forwarded-For
    volumes:
      - data:/var/lib/trustaware
      - ./site:/srv/trustaware/web:ro
      - ./study.json:/etc/trustaware/study.json:ro
    secrets:
      - admin-token
    restart: on-failure
    read_only: true
    tmpfs: [/tmp]
    cap_drop: [ALL]
    security_opt: ["no-new-privileges:true"]
  caddy:
    image: caddy:2
    ports:
      - "80:80"
      - "443:443"
    environment:
      TRUSTAWARE_SITE: ${TRUSTAWARE_SITE:?set TRUSTAWARE_SITE to the public name, e.g. study.example.org}
      TRUSTAWARE_UPSTREAM: collector:8080
    volumes:
      - ./Caddyfile:/etc/caddy/Caddyfile:ro
      - caddy-data:/data
    depends_on: [collector]
    restart: unless-stopped
volumes:
  data:
  caddy-data:
secrets:
  admin-token:
    file: ./admin-token
