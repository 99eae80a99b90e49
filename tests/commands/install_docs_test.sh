#!/usr/bin/env bash
# Installs the build into a scratch prefix and checks what a user gets from it: the man
# page of fhc-replay lists --epsilon under OPTIONS, and bash completes `fhc-replay --eps`
# to --epsilon (and fhc-plot's first word to its subcommands).
#   install_docs_test.sh BUILD_DIR SCRATCH
set -euo pipefail
build="$1"
prefix="$2/prefix"
rm -rf "$2"
mkdir -p "$2"
cmake --install "$build" --prefix "$prefix" >"$2/install.log"
fail() { echo "FAIL: $*" >&2; exit 1; }
# (grep -q reads from a here-string, not a pipe: under pipefail a grep -q that exits at its
# first match fails the pipeline when the writer then gets SIGPIPE.)

for tool in fhc-capture fhc-replay fhc-fit fhc-tune fhc-plot; do
  [ -f "$prefix/share/man/man1/$tool.1" ] || fail "no man page for $tool"
  [ -f "$prefix/share/bash-completion/completions/$tool" ] || fail "no completion for $tool"
done

page="$(MANPATH="$prefix/share/man" MANWIDTH=100 man -P cat fhc-replay 2>"$2/man.err")" ||
  fail "man fhc-replay: $(cat "$2/man.err")"
options="$(printf '%s\n' "$page" | sed -n '/^OPTIONS/,/^EXIT STATUS/p')"
grep -q -- '-E, --epsilon LIST' <<<"$options" || fail "OPTIONS lacks --epsilon: $page"
grep -q '^EXIT STATUS' <<<"$page" || fail "no EXIT STATUS section"
grep -q 'fhc-plot(1)' <<<"$page" || fail "no SEE ALSO fhc-plot(1)"

complete_words() {  # complete_words TOOL WORD... : the completions of the last word
  local tool="$1"
  shift
  bash --norc --noprofile -c '
    source "$0"
    COMP_WORDS=("$@"); COMP_CWORD=$(($# - 1))
    COMP_LINE="$*"; COMP_POINT=${#COMP_LINE}
    fn=$(complete -p "${COMP_WORDS[0]}" | sed -E "s/.* -F ([^ ]+) .*/\1/")
    "$fn" "${COMP_WORDS[0]}" "${COMP_WORDS[COMP_CWORD]}" "${COMP_WORDS[COMP_CWORD-1]}"
    printf "%s\n" "${COMPREPLY[@]}"' \
    "$prefix/share/bash-completion/completions/$tool" "$tool" "$@"
}
got="$(complete_words fhc-replay --eps)"
grep -qx -- '--epsilon' <<<"$got" || fail "fhc-replay --eps completes to: $got"
got="$(complete_words fhc-plot pa)"
[ "$got" = "paper" ] || fail "fhc-plot pa completes to: $got"
got="$(complete_words fhc-plot paper --wi)"
grep -qx -- '--without' <<<"$got" || fail "fhc-plot paper --wi completes to: $got"
got="$(complete_words fhc-tune -)"
grep -qx -- '-e' <<<"$got" || fail "fhc-tune - lacks -e: $got"
echo "ok"
