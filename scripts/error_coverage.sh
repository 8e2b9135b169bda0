#!/usr/bin/env bash
# Which user-facing error paths the tests feed: every site that makes an egom2p error
# (`EGOM2P_CHECK(...)`, `throw ...Error(...)`) in data/, framework/ and app/ (the commands),
# against the sites the tests' errors came from (EGOM2P_ERROR_SITES, which scripts/test.sh sets:
# each egom2p::Error appends the file:line where it was made). Prints the share fed per folder
# and the sites no test feeds, with their message. A report: the exit code is 0 unless --min
# PCT is given and the share of data/ + framework/ + app/ is below it.
#   scripts/error_coverage.sh SITES_LOG [--min PCT] [--quiet]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
log="${1:?usage: error_coverage.sh SITES_LOG [--min PCT] [--quiet]}"
shift
min=0
quiet=0
while (($#)); do
  case "$1" in
    --min) min="$2"; shift 2 ;;
    --quiet) quiet=1; shift ;;
    *) echo "error_coverage: unknown option $1" >&2; exit 2 ;;
  esac
done
[[ -f "$log" ]] || { echo "error_coverage: $log: no error-site log (run the tests with EGOM2P_ERROR_SITES=$log)" >&2; exit 1; }

cd "$here"
find data framework app pipeline models modalities -name '*.cpp' -o -name '*.h' | sort |
  ERROR_LOG="$log" MIN="$min" QUIET="$quiet" ROOT="$here" perl -e '
use strict; use warnings;
my %hit;  # "relative/file" -> { line => 1 }
open(my $l, "<", $ENV{ERROR_LOG}) or die "$ENV{ERROR_LOG}: $!";
while (<$l>) {
  chomp; next unless /^(.*):(\d+)$/;
  my ($f, $n) = ($1, $2);
  $f =~ s/^\Q$ENV{ROOT}\E\///; $f =~ s/^.*?\/((?:data|framework|app|pipeline|models|modalities)\/)/$1/;
  $hit{$f}{$n} = 1;
}
my (%total, %fed, @unfed);
while (my $file = <STDIN>) {
  chomp $file;
  next if $file eq "framework/runtime/error.h";  # the macro itself
  open(my $in, "<", $file) or die "$file: $!";
  my @lines = <$in>;
  for (my $i = 0; $i < @lines; ++$i) {
    my $code = $lines[$i]; $code =~ s/\/\/.*$//;
    # A macro that makes errors (its definition and continuation lines): its uses are the sites.
    next if $code =~ /^\s*#\s*define/ || ($i > 0 && $lines[$i - 1] =~ /\\\s*$/);
    next unless $code =~ /EGOM2P_CHECK\s*\(|throw\s+[\w:]*Error\s*\(/;
    my $end = $i;  # the statement runs to the line that ends with ";"
    $end++ while $end < $#lines && $lines[$end] !~ /;\s*(\/\/.*)?$/;
    my $text = join(" ", map { s/^\s+|\s+$//gr } @lines[$i..$end]);
    my ($message) = $text =~ /"((?:[^"\\]|\\.)*)"/;
    $message //= "(message built elsewhere)";
    my ($top) = $file =~ /^([^\/]+)/;
    $total{$top}++;
    my $is_fed = grep { $hit{$file}{$_} } ($i + 1 .. $end + 1);
    if ($is_fed) { $fed{$top}++; } else { push @unfed, sprintf("  %s:%d  %s", $file, $i + 1, $message); }
  }
}
my ($t, $f) = (0, 0);
printf("error paths fed by a test (sites that make an egom2p error):\n");
for my $top (sort keys %total) {
  my $n = $fed{$top} // 0;
  printf("  %-11s %4d of %4d  %5.1f %%\n", $top . "/", $n, $total{$top}, 100 * $n / $total{$top});
  if ($top =~ /^(data|framework|app)$/) { $t += $total{$top}; $f += $n; }
}
my $share = $t ? 100 * $f / $t : 100;
printf("  data/ + framework/ + app/: %d of %d, %.1f %%\n", $f, $t, $share);
if (!$ENV{QUIET}) { print "sites no test feeds:\n"; print "$_\n" for @unfed; }
exit($share + 1e-9 < $ENV{MIN} ? 1 : 0);
'
