#!/usr/bin/env bash
# Writes a test PKI and ready-to-use configs for the secure deployment (mutual TLS,
# user/password authentication, access control on the router):
#
#   scripts/make-certs.sh DIR [ROBOT_ID…]        (robot ids default to "robot")
#
# Into DIR (created if missing; files of the same names are overwritten):
#   ca.pem, ca.key                a fresh test CA (EC P-256, valid $FARE_CERT_DAYS days, 365)
#   router.pem/.key               the router's certificate: CN router, SAN = $FARE_TLS_HOST
#   robot-<id>.pem/.key, reasoner.pem/.key, operator.pem/.key
#                                 client certificates, CN = the identity's name
#   users.txt                     the router's user:password dictionary (random passwords)
#   router.json5                  zenohd config listening on tls/$FARE_TLS_LISTEN:$FARE_TLS_PORT
#   robot-<id>.json5, reasoner.json5, operator.json5
#                                 client configs dialling tls/$FARE_TLS_HOST:$FARE_TLS_PORT
# from the templates in configs/zenoh/secure/. Keys, passwords and configs are mode 600.
#
# Environment: FARE_TLS_PORT (default 7447), FARE_TLS_HOST (the name or address clients dial
# and the router certificate names; default 127.0.0.1), FARE_TLS_LISTEN (the address the
# router binds; default 127.0.0.1, use 0.0.0.0 to serve other hosts), FARE_CERT_DAYS.
# A CA made here is for tests and trials: for a real fleet keep the CA key offline.
set -euo pipefail

here="$(cd "$(dirname "$0")/.." && pwd)"
templates="$here/configs/zenoh/secure"

usage() {
  echo "usage: $0 DIR [ROBOT_ID…]" >&2
  exit 2
}
[ $# -ge 1 ] || usage
dir_arg="$1"
shift
robots=("$@")
[ ${#robots[@]} -gt 0 ] || robots=(robot)

port="${FARE_TLS_PORT:-7447}"
host="${FARE_TLS_HOST:-127.0.0.1}"
listen="${FARE_TLS_LISTEN:-127.0.0.1}"
days="${FARE_CERT_DAYS:-365}"

die() {
  echo "make-certs: $*" >&2
  exit 1
}
[[ "$port" =~ ^[0-9]+$ ]] && [ "$port" -ge 1 ] && [ "$port" -le 65535 ] ||
  die "FARE_TLS_PORT must be a port number 1-65535, got '$port'"
[[ "$days" =~ ^[0-9]+$ ]] && [ "$days" -ge 1 ] || die "FARE_CERT_DAYS must be a positive number, got '$days'"
for a in "$host" "$listen"; do
  [[ "$a" =~ ^[A-Za-z0-9.:-]+$ ]] || die "FARE_TLS_HOST/FARE_TLS_LISTEN must be a host name or address, got '$a'"
done
# The rule of fare_protocol::keys::check_robot_id: 1-64 of [A-Za-z0-9_-].
for id in "${robots[@]}"; do
  [[ "$id" =~ ^[A-Za-z0-9_-]{1,64}$ ]] || die "robot id '$id' must be 1-64 characters of [A-Za-z0-9_-]"
done
if [ "$(printf '%s\n' "${robots[@]}" | sort | uniq -d)" != "" ]; then
  die "robot ids repeat: ${robots[*]}"
fi
command -v openssl >/dev/null || die "openssl not found"

mkdir -p "$dir_arg"
dir="$(cd "$dir_arg" && pwd)"
# The path goes into JSON5 strings and the SAN list: keep it to characters that need no quoting.
[[ "$dir" =~ ^[A-Za-z0-9/._+-]+$ ]] || die "DIR '$dir' must be a path of [A-Za-z0-9/._+-]"
umask 077
cd "$dir"

# An IP address goes in as IP:, anything else as DNS:; localhost and 127.0.0.1 are always in.
if [[ "$host" =~ ^[0-9.]+$ || "$host" == *:* ]]; then san="IP:$host"; else san="DNS:$host"; fi
san="$san,IP:127.0.0.1,DNS:localhost"

key() { openssl genpkey -algorithm EC -pkeyopt ec_paramgen_curve:P-256 -out "$1.key" 2>/dev/null; }

key ca
openssl req -x509 -new -key ca.key -out ca.pem -days "$days" -subj "/CN=FARE test CA" \
  -addext "basicConstraints=critical,CA:TRUE" -addext "keyUsage=critical,keyCertSign,cRLSign"

# sign NAME EXTENSIONS: a key and a certificate with common name NAME, signed by the CA.
sign() {
  key "$1"
  openssl req -new -key "$1.key" -subj "/CN=$1" -out "$1.csr"
  printf 'basicConstraints=critical,CA:FALSE\nkeyUsage=critical,digitalSignature\n%s\n' "$2" >"$1.ext"
  openssl x509 -req -in "$1.csr" -CA ca.pem -CAkey ca.key -set_serial "0x$(openssl rand -hex 16)" \
    -days "$days" -extfile "$1.ext" -out "$1.pem" 2>/dev/null
  rm -f "$1.csr" "$1.ext"
  chmod 644 "$1.pem"
}
chmod 644 ca.pem
sign router "extendedKeyUsage=serverAuth
subjectAltName=$san"

clients=(reasoner operator)
for id in "${robots[@]}"; do clients+=("robot-$id"); done
: >users.txt
for name in "${clients[@]}"; do
  sign "$name" "extendedKeyUsage=clientAuth"
  printf '%s:%s\n' "$name" "$(openssl rand -hex 16)" >>users.txt
done

# fill TEMPLATE OUT [NAME]: the template with @DIR@, @LISTEN@, @ROUTER@, @NAME@ and @PASSWORD@
# replaced, and each "@for-each-robot" … "@end-for-each-robot" block repeated per robot with
# @ID@ replaced. Plain string replacement (no regex, no escapes) in awk.
fill() {
  local name="${3:-}" password=""
  [ -z "$name" ] || password="$(grep "^$name:" users.txt | cut -d: -f2)"
  DIR="$dir" LISTEN="tls/$listen:$port" ROUTER="tls/$host:$port" NAME="$name" \
    PASSWORD="$password" ROBOTS="${robots[*]}" TEMPLATE="configs/zenoh/secure/${1##*/}" awk '
    function repl(s, from, to,   out, i) {
      out = ""
      while ((i = index(s, from)) > 0) { out = out substr(s, 1, i - 1) to; s = substr(s, i + length(from)) }
      return out s
    }
    function common(s) {
      s = repl(s, "@DIR@", ENVIRON["DIR"]); s = repl(s, "@LISTEN@", ENVIRON["LISTEN"])
      s = repl(s, "@ROUTER@", ENVIRON["ROUTER"]); s = repl(s, "@NAME@", ENVIRON["NAME"])
      return repl(s, "@PASSWORD@", ENVIRON["PASSWORD"])
    }
    BEGIN {
      n = split(ENVIRON["ROBOTS"], ids, " ")
      print "// Written by scripts/make-certs.sh from " ENVIRON["TEMPLATE"] "."
    }
    /^[ \t]*\/\/ @for-each-robot[ \t]*$/ { inblock = 1; nb = 0; next }
    /^[ \t]*\/\/ @end-for-each-robot[ \t]*$/ {
      for (r = 1; r <= n; r++) for (k = 1; k <= nb; k++) print common(repl(block[k], "@ID@", ids[r]))
      inblock = 0; next
    }
    inblock { block[++nb] = $0; next }
    { print common($0) }
  ' "$1" >"$2"
  if grep -Eq '@[A-Z]+@|@(end-)?for-each-robot' "$2"; then die "unfilled field left in $2"; fi
}

fill "$templates/router.json5" router.json5
for name in "${clients[@]}"; do fill "$templates/client.json5" "$name.json5" "$name"; done

echo "make-certs: wrote a test CA, certificates, users.txt and configs for router, ${clients[*]} into $dir"
echo "  zenohd -c $dir/router.json5"
echo "  reasoner-service --zenoh-config $dir/reasoner.json5"
for id in "${robots[@]}"; do
  echo "  robot-agent explore --reasoner remote --robot-id $id --zenoh-config $dir/robot-$id.json5"
done
