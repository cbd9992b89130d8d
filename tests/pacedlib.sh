# Scripted angle streams for render --interactive (it_render.sh,
# it_ring_render.sh): each step waits for a frame the client wrote, never
# for a time, so what the client decides does not depend on timing.  Every
# wait is bounded (10 s).
#   paced_views: the first burst, 9 views (yaw 0..40, pitch 10); the second, 2.
#   paced_wait FILE [QUALITY]: until FILE exists (with alignQuality QUALITY).
#   paced_feed held DIR: the burst; once DIR/08.exr (a preview, the stream
#     being neither paused, with a long --pause, nor over) is there, it is
#     kept as DIR/pre08.exr and the stream ends.  Frames: 8 preview, 8 full.
#   paced_feed pause DIR: the burst; once 08.exr is full (a pause passed),
#     the second burst; once 10.exr is there, the end.  Frames: 8 preview,
#     8 full, 10 preview, 10 full.
# paced_levels FILE: the "index level" of each --stats frame line.
paced_burst() {
	awk -v n="$1" -v y0="$2" 'BEGIN {for (i = 0; i < n; i++) print y0 + 5 * i, 10}'
}
paced_wait() {
	i=0
	while [ $i -lt 100 ]; do
		if [ -f "$1" ] && { [ -z "${2:-}" ] ||
			exrheader "$1" 2>/dev/null | grep -q "alignQuality.*\"$2\""; }; then
			return 0
		fi
		sleep 0.1
		i=$((i + 1))
	done
	return 1
}
paced_feed() {
	paced_burst 9 0
	case $1 in
	held) paced_wait "$2/08.exr" && cp "$2/08.exr" "$2/pre08.exr" ;;
	pause) paced_wait "$2/08.exr" full && paced_burst 2 60 && paced_wait "$2/10.exr" ;;
	esac
}
paced_levels() {
	sed -n 's/^frame \([0-9]*\) \(preview\|full\) .*/\1 \2/p' "$1" | tr '\n' ' '
}
