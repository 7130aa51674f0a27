# DRAW check of the CAD files bench_fit writes (thesis 4.4 interpolant of Franke's function):
# OpenCASCADE reads each back, checkshape validates it, and the surface's type and poles print.
#   build/bench/bench_fit bench-out && FIT_OUT=bench-out occt-draw -b -f bench/fit_check.tcl
# Debian 12's occt-draw lacks the unversioned libTKTopTest.so etc. that pload opens; link them:
#   mkdir -p /tmp/drawlibs && for f in /usr/lib/x86_64-linux-gnu/libTK*.so.7; do
#     b=$(basename "$f" .7); [ -e "${f%.7}" ] || ln -sf "$f" /tmp/drawlibs/$b; done
#   and run with LD_LIBRARY_PATH=/tmp/drawlibs.
pload MODELING DATAEXCHANGE
set dir bench-out
if {[info exists env(FIT_OUT)]} { set dir $env(FIT_OUT) }
foreach {name reader} {franke.step stepread franke.igs igesread \
                       franke_trimmed.step stepread franke_trimmed.igs igesread} {
  puts "== $name"
  $reader $dir/$name shape *
  set s shape
  if {[isdraw shape_1]} { set s shape_1 }
  set faces [explode $s F]
  if {[llength $faces] == 0} { set faces [list $s] }  ;# the shape is the face itself
  puts "faces: [llength $faces]"
  puts [checkshape $s]
  mksurface surf [lindex $faces 0]
  puts [lrange [dump surf] 0 12]
  puts [nbshapes $s]
  unset -nocomplain shape shape_1
}
exit
