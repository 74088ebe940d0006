# Continuous poses in a `camploc replay report --csv` table (pose_source
# "continuous": LocalizationStatus PoseSource 0, a pose from verified
# reference views, not a cell answer). Prints their count, the median and
# 90th percentile of their position error (m) and the fraction within 3
# published position sigmas: "COUNT MEDIAN P90 WITHIN3".
# Columns: 13 position_error_m, 16 position_sigma_m, 18 pose_source.
BEGIN { FS = "," }
NR > 1 && $13 != "" && $18 == "continuous" {
    e[n++] = $13 + 0
    if ($16 != "" && $13 + 0 <= 3 * $16) within3++
}
function pct(q,    r, lo, f) {
    r = q * (n - 1)
    lo = int(r)
    f = r - lo
    return lo + 1 < n ? e[lo] + f * (e[lo + 1] - e[lo]) : e[lo]
}
END {
    if (n == 0) { print "0 0 0 0"; exit }
    # Insertion sort: a few hundred values, and mawk has no asort.
    for (i = 1; i < n; i++) {
        v = e[i]
        for (j = i - 1; j >= 0 && e[j] > v; j--) e[j + 1] = e[j]
        e[j + 1] = v
    }
    printf "%d %.3f %.3f %.4f\n", n, pct(0.5), pct(0.9), within3 / n
}
