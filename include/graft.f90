! graft.f90 - Fortran 2003 bind(C) interface to graft (include/graft.h).
!
!   use graft
!   type(c_ptr) :: ctx
!   type(gr_mesh) :: m
!   rc = gr_ctx_create(ctx)
!   rc = gr_mesh_read(ctx, "wing.lb8.ugrid"//c_null_char, m)
!   call c_f_pointer(m%xyz, xyz, [3, m%nnode])   ! xyz(1:3, 1:nnode)
!   call c_f_pointer(m%tet, tet, [4, m%ntet])    ! 0-based node ids
!   call gr_mesh_free(ctx, m)
!   call gr_ctx_destroy(ctx)
!
! Strings passed to C end with c_null_char; gr_message(ctx) returns the last
! error message as a Fortran string.  Indices in the arrays are 0-based, as in C.
module graft
  use, intrinsic :: iso_c_binding
  implicit none

  integer(c_int), parameter :: GR_OK = 0, GR_ENOMEM = -1, GR_EINVAL = -2, GR_EIO = -3, &
       GR_EFORMAT = -4, GR_ERANGE = -5, GR_EGEOM = -6, GR_EMESH = -7, GR_EUNSUPPORTED = -8, &
       GR_EFAIL = -9
  integer(c_int), parameter :: GR_BC_NONE = 0, GR_BC_WALL = 1, GR_BC_ADJACENT = 2, &
       GR_BC_FIXED_ADJACENT = 3, GR_BC_FIXED = 4, GR_BC_INNER_TET = 5, GR_BC_INNER_LAYER = 6
  integer(c_int), parameter :: GR_TET = 0, GR_PYR = 1, GR_PRI = 2, GR_HEX = 3
  integer, parameter :: GR_NAME_MAX = 64

  type, bind(C) :: gr_zone
     integer(c_int32_t) :: tag
     integer(c_int32_t) :: type
     character(kind=c_char) :: name(GR_NAME_MAX)
  end type gr_zone

  ! Mirrors struct gr_mesh: counts and pointers to flat arrays.
  type, bind(C) :: gr_mesh
     integer(c_int32_t) :: nnode
     type(c_ptr) :: xyz = c_null_ptr
     integer(c_int32_t) :: ntri
     type(c_ptr) :: tri = c_null_ptr
     type(c_ptr) :: tri_zone = c_null_ptr
     integer(c_int32_t) :: nquad
     type(c_ptr) :: quad = c_null_ptr
     type(c_ptr) :: quad_zone = c_null_ptr
     integer(c_int32_t) :: ntet
     type(c_ptr) :: tet = c_null_ptr
     integer(c_int32_t) :: npyr
     type(c_ptr) :: pyr = c_null_ptr
     integer(c_int32_t) :: npri
     type(c_ptr) :: pri = c_null_ptr
     integer(c_int32_t) :: nhex
     type(c_ptr) :: hex = c_null_ptr
     integer(c_int32_t) :: nzone
     type(c_ptr) :: zone = c_null_ptr
  end type gr_mesh

  ! Mirrors struct gr_vol_params: the baseline parameters (input file E).
  type, bind(C) :: gr_vol_params
     real(c_double) :: first_height, growth_ratio
     integer(c_int32_t) :: layers
     real(c_double) :: total_height, convex_angle, surface_size, gradation, farfield
     integer(c_int32_t) :: has_box
     real(c_double) :: box(6)
     integer(c_int32_t) :: sym_axis
     real(c_double) :: sym_value, alpha, feature_angle, merge_tol
     integer(c_int32_t) :: surface_method
  end type gr_vol_params

  interface
     function gr_ctx_create(ctx) bind(C, name="gr_ctx_create")
       import :: c_ptr, c_int
       type(c_ptr), intent(out) :: ctx
       integer(c_int) :: gr_ctx_create
     end function gr_ctx_create

     subroutine gr_ctx_destroy(ctx) bind(C, name="gr_ctx_destroy")
       import :: c_ptr
       type(c_ptr), value :: ctx
     end subroutine gr_ctx_destroy

     function gr_ctx_message_c(ctx) bind(C, name="gr_ctx_message")
       import :: c_ptr
       type(c_ptr), value :: ctx
       type(c_ptr) :: gr_ctx_message_c
     end function gr_ctx_message_c

     function gr_strerror_c(code) bind(C, name="gr_strerror")
       import :: c_ptr, c_int
       integer(c_int), value :: code
       type(c_ptr) :: gr_strerror_c
     end function gr_strerror_c

     subroutine gr_mesh_init(m) bind(C, name="gr_mesh_init")
       import :: gr_mesh
       type(gr_mesh), intent(inout) :: m
     end subroutine gr_mesh_init

     subroutine gr_mesh_free(ctx, m) bind(C, name="gr_mesh_free")
       import :: c_ptr, gr_mesh
       type(c_ptr), value :: ctx
       type(gr_mesh), intent(inout) :: m
     end subroutine gr_mesh_free

     function gr_mesh_read(ctx, path, m) bind(C, name="gr_mesh_read")
       import :: c_ptr, c_int, c_char, gr_mesh
       type(c_ptr), value :: ctx
       character(kind=c_char), intent(in) :: path(*)
       type(gr_mesh), intent(inout) :: m
       integer(c_int) :: gr_mesh_read
     end function gr_mesh_read

     ! opts: pass c_null_ptr for the defaults.
     function gr_mesh_write(ctx, path, m, opts) bind(C, name="gr_mesh_write")
       import :: c_ptr, c_int, c_char, gr_mesh
       type(c_ptr), value :: ctx
       character(kind=c_char), intent(in) :: path(*)
       type(gr_mesh), intent(in) :: m
       type(c_ptr), value :: opts
       integer(c_int) :: gr_mesh_write
     end function gr_mesh_write

     subroutine gr_vol_params_default(p) bind(C, name="gr_vol_params_default")
       import :: gr_vol_params
       type(gr_vol_params), intent(out) :: p
     end subroutine gr_vol_params_default

     function gr_vol_params_read(ctx, path, p) bind(C, name="gr_vol_params_read")
       import :: c_ptr, c_int, c_char, gr_vol_params
       type(c_ptr), value :: ctx
       character(kind=c_char), intent(in) :: path(*)
       type(gr_vol_params), intent(inout) :: p
       integer(c_int) :: gr_vol_params_read
     end function gr_vol_params_read

     ! key and value NUL-terminated, e.g. "layers"//c_null_char
     function gr_vol_params_set(ctx, p, key, value, where) bind(C, name="gr_vol_params_set")
       import :: c_ptr, c_int, c_char, gr_vol_params
       type(c_ptr), value :: ctx
       type(gr_vol_params), intent(inout) :: p
       character(kind=c_char), intent(in) :: key(*), value(*), where(*)
       integer(c_int) :: gr_vol_params_set
     end function gr_vol_params_set

     ! The baseline hybrid mesh from a wall surface; rep: pass c_null_ptr.
     function gr_mesh_make(ctx, geom, p, m, rep) bind(C, name="gr_mesh_make")
       import :: c_ptr, c_int, gr_mesh, gr_vol_params
       type(c_ptr), value :: ctx
       type(gr_mesh), intent(in) :: geom
       type(gr_vol_params), intent(in) :: p
       type(gr_mesh), intent(inout) :: m
       type(c_ptr), value :: rep
       integer(c_int) :: gr_mesh_make
     end function gr_mesh_make

     function gr_alloc(ctx, n, size) bind(C, name="gr_alloc")
       import :: c_ptr, c_size_t
       type(c_ptr), value :: ctx
       integer(c_size_t), value :: n, size
       type(c_ptr) :: gr_alloc
     end function gr_alloc

     subroutine gr_free(ctx, p) bind(C, name="gr_free")
       import :: c_ptr
       type(c_ptr), value :: ctx, p
     end subroutine gr_free

     function gr_orient2d(a, b, c) bind(C, name="gr_orient2d")
       import :: c_double
       real(c_double), intent(in) :: a(2), b(2), c(2)
       real(c_double) :: gr_orient2d
     end function gr_orient2d

     function gr_orient3d(a, b, c, d) bind(C, name="gr_orient3d")
       import :: c_double
       real(c_double), intent(in) :: a(3), b(3), c(3), d(3)
       real(c_double) :: gr_orient3d
     end function gr_orient3d

     function gr_incircle(a, b, c, d) bind(C, name="gr_incircle")
       import :: c_double
       real(c_double), intent(in) :: a(2), b(2), c(2), d(2)
       real(c_double) :: gr_incircle
     end function gr_incircle

     function gr_insphere(a, b, c, d, e) bind(C, name="gr_insphere")
       import :: c_double
       real(c_double), intent(in) :: a(3), b(3), c(3), d(3), e(3)
       real(c_double) :: gr_insphere
     end function gr_insphere

     function gr_tri_tri_overlap(t1, t2) bind(C, name="gr_tri_tri_overlap")
       import :: c_double, c_int
       real(c_double), intent(in) :: t1(9), t2(9)
       integer(c_int) :: gr_tri_tri_overlap
     end function gr_tri_tri_overlap

     ! kind: GR_TET..GR_HEX; nodes: 0-based ids into xyz(3, *)
     function gr_elem_volume(kind, xyz, nodes) bind(C, name="gr_elem_volume")
       import :: c_double, c_int, c_int32_t
       integer(c_int), value :: kind
       real(c_double), intent(in) :: xyz(*)
       integer(c_int32_t), intent(in) :: nodes(*)
       real(c_double) :: gr_elem_volume
     end function gr_elem_volume

     function gr_vinokur(ctx, length, n, s0, s1, x) bind(C, name="gr_vinokur")
       import :: c_ptr, c_double, c_int, c_int32_t
       type(c_ptr), value :: ctx
       real(c_double), value :: length, s0, s1
       integer(c_int32_t), value :: n
       real(c_double), intent(out) :: x(*)
       integer(c_int) :: gr_vinokur
     end function gr_vinokur

     ! Octree over ntri triangles tri(3, ntri) (0-based ids into xyz(3, *)); the
     ! tree keeps pointers to xyz and tri: keep them alive and unchanged
     ! (declare them target).  Free with gr_octree_free.
     function gr_octree_build_tris(ctx, xyz, tri, ntri, t) bind(C, name="gr_octree_build_tris")
       import :: c_ptr, c_int, c_int32_t, c_double
       type(c_ptr), value :: ctx
       real(c_double), intent(in) :: xyz(*)
       integer(c_int32_t), intent(in) :: tri(*)
       integer(c_int32_t), value :: ntri
       type(c_ptr), intent(out) :: t
       integer(c_int) :: gr_octree_build_tris
     end function gr_octree_build_tris

     ! The winding-number expansion of a triangle tree (gr_winding_numbers
     ! makes it itself); call before the tree is shared between threads.
     function gr_octree_prepare_winding(ctx, t) bind(C, name="gr_octree_prepare_winding")
       import :: c_ptr, c_int
       type(c_ptr), value :: ctx, t
       integer(c_int) :: gr_octree_prepare_winding
     end function gr_octree_prepare_winding

     subroutine gr_octree_free(ctx, t) bind(C, name="gr_octree_free")
       import :: c_ptr
       type(c_ptr), value :: ctx, t
     end subroutine gr_octree_free

     ! Nearest triangle (0-based, -1 for a non-finite point) of each of n points
     ! p(3, n), with the closest points and distances (wall distance); nthread 0
     ! = every core.
     function gr_octree_nearest_tris(ctx, t, n, p, nthread, id, closest, dist) &
          bind(C, name="gr_octree_nearest_tris")
       import :: c_ptr, c_int, c_int32_t, c_double
       type(c_ptr), value :: ctx, t
       integer(c_int32_t), value :: n
       real(c_double), intent(in) :: p(*)
       integer(c_int), value :: nthread
       integer(c_int32_t), intent(out) :: id(*)
       real(c_double), intent(out) :: closest(*), dist(*)
       integer(c_int) :: gr_octree_nearest_tris
     end function gr_octree_nearest_tris

     ! Generalised winding numbers of n points p(3, n) (about 1 inside, 0 outside).
     function gr_winding_numbers(ctx, t, n, p, nthread, w) bind(C, name="gr_winding_numbers")
       import :: c_ptr, c_int, c_int32_t, c_double
       type(c_ptr), value :: ctx, t
       integer(c_int32_t), value :: n
       real(c_double), intent(in) :: p(*)
       integer(c_int), value :: nthread
       real(c_double), intent(out) :: w(*)
       integer(c_int) :: gr_winding_numbers
     end function gr_winding_numbers

     function gr_c_strlen(s) bind(C, name="strlen")
       import :: c_ptr, c_size_t
       type(c_ptr), value :: s
       integer(c_size_t) :: gr_c_strlen
     end function gr_c_strlen
  end interface

contains

  ! A C string as a Fortran string.
  function gr_c_string(p) result(s)
    type(c_ptr), intent(in) :: p
    character(len=:), allocatable :: s
    character(kind=c_char), pointer :: chars(:)
    integer :: n, i
    n = int(gr_c_strlen(p))
    call c_f_pointer(p, chars, [n])
    allocate(character(len=n) :: s)
    do i = 1, n
       s(i:i) = chars(i)
    end do
  end function gr_c_string

  ! The context's last error message.
  function gr_message(ctx) result(s)
    type(c_ptr), intent(in) :: ctx
    character(len=:), allocatable :: s
    s = gr_c_string(gr_ctx_message_c(ctx))
  end function gr_message

  function gr_strerror(code) result(s)
    integer(c_int), intent(in) :: code
    character(len=:), allocatable :: s
    s = gr_c_string(gr_strerror_c(code))
  end function gr_strerror
end module graft
