# riverblock — sourced by the scripts that need Debian packages (setup.sh, fuzz.sh).
# rb_install_packages TAG PACKAGE...: apt-get install those of PACKAGE... that dpkg does not list
# as installed (with sudo unless root); TAG names the caller in the message.
rb_install_packages() {
  local tag="$1"
  shift
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "riverblock $tag: installing ${#missing[@]} Debian package(s): ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    $sudo apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  fi
}
