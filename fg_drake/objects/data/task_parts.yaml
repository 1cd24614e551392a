# Task-part annotation table: for every catalog class, which tasks it is compatible with, which part(s) a
# task-oriented grasp must hold and which part(s) must stay free. The guide is docs/annotations.md.
#
#   grasp: every contact of the gripper pads lies on one of these parts (any one of them is enough)
#   free:  no part of the gripper (pads, fingers, palm) touches these parts
#   parts listed in neither may be brushed by the fingers but not held
#   a task not listed under a class is incompatible with that class
#
# Handover convention: the robot holds the part the receiver does not need, so the receiver can take the part a
# person uses the object by (usually the handle); sharp edges and hot plates stay free for everyone.
version: 1
classes:
  mug:
    parts: [body, handle]
    tasks:
      drink:    {grasp: [handle], free: [], why: "the lip must stay free for the mouth; a mug is held by its handle to drink"}
      pour:     {grasp: [handle], free: [], why: "the handle gives the leverage to tilt the mug; the rim must stay clear for the liquid"}
      hang:     {grasp: [body], free: [handle], why: "the handle loop goes over the hook, so the gripper holds the body"}
      pick up:  {grasp: [handle, body], free: [], why: "either the handle or the body gives a stable hold"}
      lift:     {grasp: [handle], free: [], why: "lifting a mug that may hold a hot drink is done by the handle"}
      handover: {grasp: [body], free: [handle], why: "the receiver takes the mug by its handle"}
  coffee mug:
    parts: [body, handle]
    tasks:
      drink:    {grasp: [handle], free: [], why: "the lip stays free for the mouth; a hot coffee mug is held by its handle"}
      pour:     {grasp: [handle], free: [], why: "tilting by the handle keeps the hand away from the hot body"}
      hang:     {grasp: [body], free: [handle], why: "the handle loop goes over the mug-tree hook"}
      pick up:  {grasp: [handle, body], free: [], why: "handle or body both give a stable hold"}
      lift:     {grasp: [handle], free: [], why: "the body may be hot; lift by the handle"}
      handover: {grasp: [body], free: [handle], why: "the receiver takes the mug by its handle"}
  beer mug:
    parts: [body, handle]
    tasks:
      drink:    {grasp: [handle], free: [], why: "a heavy glass stein is held by its handle; the rim stays free"}
      pour:     {grasp: [handle], free: [], why: "the handle carries the weight while tilting"}
      pick up:  {grasp: [handle, body], free: [], why: "handle or body both hold"}
      lift:     {grasp: [handle], free: [], why: "a full stein is lifted by the handle"}
      handover: {grasp: [body], free: [handle], why: "the receiver takes the stein by its handle"}
  cup:
    parts: [body]
    tasks:
      drink:    {grasp: [body], free: [], why: "a glass without handle is held around its lower body; the rim stays for the mouth"}
      pour:     {grasp: [body], free: [], why: "the body is the only part to hold while tilting"}
      pick up:  {grasp: [body], free: [], why: "the body is the only part"}
      lift:     {grasp: [body], free: [], why: "the body is the only part"}
      handover: {grasp: [body], free: [], why: "hold the glass low on the body so the receiver can take it higher up"}
  measuring cup:
    parts: [body, handle]
    tasks:
      pour:     {grasp: [handle], free: [], why: "the stick handle tilts the cup; the rim and spout side stay clear"}
      scoop:    {grasp: [handle], free: [body], why: "the cup dips into flour or sugar, the hand stays on the handle"}
      ladle:    {grasp: [handle], free: [body], why: "dipping liquid out of a pot needs the cup free and the handle held"}
      pick up:  {grasp: [handle, body], free: [], why: "handle or body hold"}
      lift:     {grasp: [handle], free: [], why: "a filled cup is lifted by its handle"}
      handover: {grasp: [body], free: [handle], why: "the receiver takes the handle"}
  pitcher:
    parts: [body, handle]
    tasks:
      pour:     {grasp: [handle], free: [], why: "a full jug is tilted by its handle"}
      pick up:  {grasp: [handle], free: [], why: "the body is too wide for the gripper's stroke; the handle holds"}
      lift:     {grasp: [handle], free: [], why: "the handle carries the weight"}
      handover: {grasp: [body], free: [handle], why: "the receiver takes the handle; the robot pinches the rim of the body"}
  bottle:
    parts: [body, neck, cap]
    tasks:
      drink:    {grasp: [body], free: [neck, cap], why: "the neck goes to the mouth, so the hand is on the body"}
      pour:     {grasp: [body], free: [neck, cap], why: "the body carries the weight; the neck must be clear for the flow"}
      open:     {grasp: [cap], free: [], why: "opening turns the cap, so the cap is what is held"}
      screw:    {grasp: [cap], free: [], why: "screwing the cap on turns the cap"}
      shake:    {grasp: [body], free: [], why: "shaking needs a firm hold on the heavy body"}
      dispense: {grasp: [body], free: [neck, cap], why: "dispensing tilts or squeezes the body; the opening stays clear"}
      squeeze:  {grasp: [body], free: [neck, cap], why: "a squeeze bottle is squeezed at its body"}
      pick up:  {grasp: [body, neck], free: [], why: "body or neck hold"}
      lift:     {grasp: [body], free: [], why: "the body carries the weight"}
      handover: {grasp: [neck, cap], free: [body], why: "the receiver takes the body"}
  vase:
    parts: [body, neck]
    tasks:
      pour:     {grasp: [neck], free: [], why: "emptying a vase is done holding the narrow neck"}
      pick up:  {grasp: [neck, body], free: [], why: "neck or body hold"}
      lift:     {grasp: [neck], free: [], why: "the narrow neck is within the gripper's stroke; the body often is not"}
      handover: {grasp: [neck], free: [body], why: "the receiver takes the body in both hands"}
  cereal bowl:
    parts: [body]
    tasks:
      pour:     {grasp: [body], free: [], why: "the rim of the body is pinched to tip the bowl"}
      pick up:  {grasp: [body], free: [], why: "the body (rim) is the only part"}
      lift:     {grasp: [body], free: [], why: "the body (rim) is the only part"}
      handover: {grasp: [body], free: [], why: "the robot pinches one side of the rim; the receiver takes the other"}
  mixing bowl:
    parts: [body]
    tasks:
      mix:      {grasp: [body], free: [], why: "the bowl is held steady at its rim while the contents are mixed"}
      pour:     {grasp: [body], free: [], why: "the rim is pinched to tip the bowl"}
      pick up:  {grasp: [body], free: [], why: "the body is the only part"}
      lift:     {grasp: [body], free: [], why: "the body is the only part"}
      handover: {grasp: [body], free: [], why: "the robot pinches one side of the rim; the receiver takes the other"}
  saltshaker:
    parts: [body, cap]
    tasks:
      shake:    {grasp: [body], free: [cap], why: "the perforated cap must stay free for the salt"}
      dispense: {grasp: [body], free: [cap], why: "the salt leaves through the cap's holes"}
      pick up:  {grasp: [body, cap], free: [], why: "body or cap hold"}
      lift:     {grasp: [body], free: [], why: "the body carries the weight"}
      handover: {grasp: [cap], free: [body], why: "the receiver takes the body to shake it"}
  pepper mill:
    parts: [body, head]
    tasks:
      grind:    {grasp: [body], free: [head], why: "the body is held while the head is turned to grind"}
      dispense: {grasp: [body], free: [head], why: "grinding pepper out: body held, head turned"}
      pick up:  {grasp: [body], free: [], why: "the body holds"}
      lift:     {grasp: [body], free: [], why: "the body holds"}
      handover: {grasp: [head], free: [body], why: "the receiver takes the body to grind"}
  hair spray:
    parts: [body, cap]
    tasks:
      spray:    {grasp: [body], free: [cap], why: "the valve and nozzle under the cap must stay free"}
      shake:    {grasp: [body], free: [], why: "an aerosol can is shaken by its body"}
      dispense: {grasp: [body], free: [cap], why: "dispensing sprays from the top"}
      pick up:  {grasp: [body], free: [], why: "the can body holds"}
      lift:     {grasp: [body], free: [], why: "the can body holds"}
      handover: {grasp: [cap], free: [body], why: "the receiver takes the can body"}
  watering can:
    parts: [body, handle, spout]
    tasks:
      pour:     {grasp: [handle], free: [spout], why: "the can is tilted by its handle; the spout must be clear"}
      spray:    {grasp: [handle], free: [spout], why: "sprinkling through the rose: handle held, spout clear"}
      pick up:  {grasp: [handle], free: [], why: "the handle is made for carrying"}
      lift:     {grasp: [handle], free: [], why: "the handle carries a full can"}
      handover: {grasp: [body], free: [handle], why: "the receiver takes the handle"}
  funnel:
    parts: [cone, stem]
    tasks:
      funnel:   {grasp: [cone], free: [stem], why: "the stem goes into the bottle mouth, the cone is held"}
      pick up:  {grasp: [cone, stem], free: [], why: "cone rim or stem hold"}
      lift:     {grasp: [stem], free: [], why: "the stem is a compact grip"}
      handover: {grasp: [stem], free: [cone], why: "the receiver takes the cone"}
  frying pan:
    parts: [body, handle]
    tasks:
      saute:    {grasp: [handle], free: [body], why: "the pan is tossed by its handle; the hot body stays free"}
      flip:     {grasp: [handle], free: [body], why: "flipping food by tossing: handle only"}
      pour:     {grasp: [handle], free: [body], why: "the handle tilts the pan; the body is hot"}
      hang:     {grasp: [body], free: [handle], why: "the hole at the handle's end goes on the hook"}
      pick up:  {grasp: [handle], free: [], why: "the handle is made to be held"}
      lift:     {grasp: [handle], free: [], why: "the handle carries the pan"}
      handover: {grasp: [body], free: [handle], why: "the receiver takes the handle"}
  saucepan:
    parts: [body, handle]
    tasks:
      saute:    {grasp: [handle], free: [body], why: "cooking: handle held, hot body free"}
      pour:     {grasp: [handle], free: [body], why: "the handle tilts the pan"}
      pick up:  {grasp: [handle], free: [], why: "the handle is made to be held"}
      lift:     {grasp: [handle], free: [], why: "the handle carries the pan"}
      handover: {grasp: [body], free: [handle], why: "the receiver takes the handle"}
  saucepot:
    parts: [body, handles]
    tasks:
      pour:     {grasp: [handles], free: [], why: "a pot is tilted by a side handle"}
      pick up:  {grasp: [handles], free: [], why: "the side handles are the only grips within the stroke"}
      lift:     {grasp: [handles], free: [], why: "the side handles carry the pot"}
      handover: {grasp: [body], free: [handles], why: "the robot pinches the rim; the receiver takes the handles"}
  mortar:
    parts: [body]
    tasks:
      grind:    {grasp: [body], free: [], why: "the mortar is held steady while the pestle grinds inside"}
      crush:    {grasp: [body], free: [], why: "the mortar is held steady while spices are crushed in it"}
      pick up:  {grasp: [body], free: [], why: "the body is the only part"}
      lift:     {grasp: [body], free: [], why: "the body is the only part"}
      handover: {grasp: [body], free: [], why: "the body is the only part"}
  sieve:
    parts: [bowl, handle]
    tasks:
      sift:     {grasp: [handle], free: [bowl], why: "the mesh bowl is shaken by its handle"}
      strain:   {grasp: [handle], free: [bowl], why: "liquid drains through the bowl held by the handle"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bowl], free: [handle], why: "the receiver takes the handle; the robot pinches the rim"}
  strainer:
    parts: [bowl, handle]
    tasks:
      strain:   {grasp: [handle], free: [bowl], why: "the bowl is held over the cup by the handle"}
      sift:     {grasp: [handle], free: [bowl], why: "dusting sugar: tap the bowl held by its handle"}
      skim:     {grasp: [handle], free: [bowl], why: "the small bowl lifts foam off a liquid"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bowl], free: [handle], why: "the receiver takes the handle"}
  colander:
    parts: [body, handles]
    tasks:
      strain:   {grasp: [handles], free: [], why: "the colander is carried and tipped by its side handles"}
      pick up:  {grasp: [handles], free: [], why: "the handles are the grips within the stroke"}
      lift:     {grasp: [handles], free: [], why: "the handles carry it"}
      handover: {grasp: [body], free: [handles], why: "the robot pinches the rim; the receiver takes the handles"}
  knife:
    parts: [handle, blade_spine, blade_edge]
    tasks:
      cut:      {grasp: [handle], free: [blade_spine, blade_edge], why: "the whole blade must be free to cut"}
      slice:    {grasp: [handle], free: [blade_spine, blade_edge], why: "slicing draws the whole blade through the food"}
      peel:     {grasp: [handle], free: [blade_edge], why: "the edge must be free to peel"}
      stab:     {grasp: [handle], free: [blade_spine, blade_edge], why: "stabbing drives the blade by the handle"}
      skewer:   {grasp: [handle], free: [blade_spine, blade_edge], why: "the tip pierces the food; the hand is on the handle"}
      sharpen:  {grasp: [handle], free: [blade_edge], why: "the edge is drawn along the steel; hold the handle"}
      pick up:  {grasp: [handle], free: [blade_edge], why: "never hold a knife by its edge"}
      lift:     {grasp: [handle], free: [blade_edge], why: "never hold a knife by its edge"}
      handover: {grasp: [blade_spine], free: [handle, blade_edge], why: "the receiver takes the handle; the giver holds the blunt spine, never the edge"}
  fork:
    parts: [handle, tines]
    tasks:
      mash:      {grasp: [handle], free: [tines], why: "the tines press the food; the handle is held"}
      mix:       {grasp: [handle], free: [tines], why: "the tines whip the mixture"}
      stir:      {grasp: [handle], free: [tines], why: "the tines move through the food"}
      poke:      {grasp: [handle], free: [tines], why: "the tines poke"}
      stab:      {grasp: [handle], free: [tines], why: "the tines pierce"}
      skewer:    {grasp: [handle], free: [tines], why: "the tines pierce and hold a piece of food"}
      tenderize: {grasp: [handle], free: [tines], why: "pricking meat with the tines"}
      pick up:   {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:      {grasp: [handle], free: [], why: "the handle is the grip"}
      handover:  {grasp: [tines], free: [handle], why: "the receiver takes the handle"}
  tablespoon:
    parts: [bowl, handle]
    tasks:
      scoop:    {grasp: [handle], free: [bowl], why: "the bowl scoops"}
      stir:     {grasp: [handle], free: [bowl], why: "the bowl stirs"}
      mix:      {grasp: [handle], free: [bowl], why: "the bowl mixes"}
      skim:     {grasp: [handle], free: [bowl], why: "the bowl lifts the fat off the surface"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bowl], free: [handle], why: "the receiver takes the handle"}
  wooden spoon:
    parts: [bowl, handle]
    tasks:
      stir:     {grasp: [handle], free: [bowl], why: "the bowl stirs; hold the long handle away from the heat"}
      mix:      {grasp: [handle], free: [bowl], why: "the bowl mixes"}
      saute:    {grasp: [handle], free: [bowl], why: "the bowl turns the food in the pan"}
      scoop:    {grasp: [handle], free: [bowl], why: "the bowl scoops"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bowl], free: [handle], why: "the receiver takes the handle"}
  ice cream scoop:
    parts: [bowl, handle]
    tasks:
      scoop:    {grasp: [handle], free: [bowl], why: "the bowl cuts into the ice cream; the handle takes the force"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bowl], free: [handle], why: "the receiver takes the handle"}
  ladle:
    parts: [bowl, handle]
    tasks:
      ladle:    {grasp: [handle], free: [bowl], why: "the bowl dips into the pot; the hand is far up the handle"}
      scoop:    {grasp: [handle], free: [bowl], why: "the bowl scoops"}
      pour:     {grasp: [handle], free: [bowl], why: "the bowl is tipped by the handle"}
      skim:     {grasp: [handle], free: [bowl], why: "the bowl skims the surface"}
      stir:     {grasp: [handle], free: [bowl], why: "the bowl stirs the pot"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bowl], free: [handle], why: "the receiver takes the handle"}
  skimmer:
    parts: [bowl, handle]
    tasks:
      skim:     {grasp: [handle], free: [bowl], why: "the perforated head skims foam"}
      strain:   {grasp: [handle], free: [bowl], why: "the head lifts food out and lets the liquid drain"}
      scoop:    {grasp: [handle], free: [bowl], why: "the head scoops"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bowl], free: [handle], why: "the receiver takes the handle"}
  spatula:
    parts: [handle, head]
    tasks:
      flip:     {grasp: [handle], free: [head], why: "the head slides under the food"}
      scrape:   {grasp: [handle], free: [head], why: "the head's edge scrapes the bowl"}
      stir:     {grasp: [handle], free: [head], why: "the head stirs"}
      mix:      {grasp: [handle], free: [head], why: "the head folds the mixture"}
      saute:    {grasp: [handle], free: [head], why: "the head turns the food in the pan"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle"}
  flat spatula:
    parts: [handle, head]
    tasks:
      scrape:   {grasp: [handle], free: [head], why: "the blade's edge scrapes"}
      flatten:  {grasp: [handle], free: [head], why: "the flat blade smooths icing or dough flat"}
      flip:     {grasp: [handle], free: [head], why: "the thin blade slides under a crepe"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle"}
  pancake turner:
    parts: [handle, head]
    tasks:
      flip:     {grasp: [handle], free: [head], why: "the wide head slides under the pancake"}
      flatten:  {grasp: [handle], free: [head], why: "the head presses a burger flat"}
      scrape:   {grasp: [handle], free: [head], why: "the head's edge scrapes the griddle"}
      saute:    {grasp: [handle], free: [head], why: "the head turns the food in the pan"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle"}
  slicer:
    parts: [handle, head]
    tasks:
      slice:    {grasp: [handle], free: [head], why: "the head's slot is drawn over the cheese"}
      cut:      {grasp: [handle], free: [head], why: "the head's edge cuts"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle; the robot holds the flat head"}
  whisk:
    parts: [handle, wires]
    tasks:
      mix:      {grasp: [handle], free: [wires], why: "the wires whip through the mixture"}
      stir:     {grasp: [handle], free: [wires], why: "the wires stir"}
      pick up:  {grasp: [handle], free: [], why: "the wires bend; the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [wires], free: [handle], why: "the receiver takes the handle"}
  masher:
    parts: [handle, head]
    tasks:
      mash:     {grasp: [handle], free: [head], why: "the plate presses down on the food"}
      crush:    {grasp: [handle], free: [head], why: "the plate crushes"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle"}
  peeler:
    parts: [handle, frame, blade]
    tasks:
      peel:     {grasp: [handle], free: [frame, blade], why: "the blade between the arms runs over the vegetable"}
      pick up:  {grasp: [handle], free: [blade], why: "the handle is the grip; keep off the blade"}
      lift:     {grasp: [handle], free: [blade], why: "the handle is the grip"}
      handover: {grasp: [frame], free: [handle, blade], why: "the receiver takes the handle; the giver holds the frame, not the blade"}
  scissors:
    parts: [handles, blades]
    tasks:
      cut:      {grasp: [handles], free: [blades], why: "the blades close on the material"}
      sharpen:  {grasp: [handles], free: [blades], why: "the blades are drawn over the sharpener"}
      pick up:  {grasp: [handles], free: [], why: "the loops are the grip"}
      lift:     {grasp: [handles], free: [], why: "the loops are the grip"}
      handover: {grasp: [blades], free: [handles], why: "closed scissors are passed blades first, loops to the receiver"}
  rolling pin:
    parts: [barrel, handles]
    tasks:
      roll:      {grasp: [handles], free: [barrel], why: "the barrel rolls over the dough"}
      flatten:   {grasp: [handles], free: [barrel], why: "the barrel presses the dough flat"}
      crush:     {grasp: [handles], free: [barrel], why: "the barrel crushes biscuits or nuts"}
      pound:     {grasp: [handles], free: [barrel], why: "the barrel pounds"}
      tenderize: {grasp: [handles], free: [barrel], why: "the barrel beats the meat"}
      pick up:   {grasp: [handles, barrel], free: [], why: "handle or barrel hold"}
      lift:      {grasp: [handles], free: [], why: "a handle is the grip"}
      handover:  {grasp: [barrel], free: [handles], why: "the receiver takes the handles"}
  tongs:
    parts: [handle, tips]
    tasks:
      squeeze:  {grasp: [handle], free: [tips], why: "squeezing the arms closes the tips on the food"}
      clip:     {grasp: [handle], free: [tips], why: "the tips clamp the item"}
      flip:     {grasp: [handle], free: [tips], why: "the tips turn the food over"}
      pick up:  {grasp: [handle], free: [], why: "the rear arms are the grip"}
      lift:     {grasp: [handle], free: [], why: "the rear arms are the grip"}
      handover: {grasp: [tips], free: [handle], why: "the receiver takes the arms"}
  grater:
    parts: [handle, blade]
    tasks:
      grate:    {grasp: [handle], free: [blade], why: "the food is rubbed over the blade"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [blade], free: [handle], why: "the receiver takes the handle"}
  reamer:
    parts: [handle, head]
    tasks:
      juice:    {grasp: [handle], free: [head], why: "the ribbed cone is twisted into the fruit"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle"}
  garlic press:
    parts: [handles, head]
    tasks:
      crush:    {grasp: [handles], free: [head], why: "squeezing the arms drives the plunger into the chamber"}
      squeeze:  {grasp: [handles], free: [head], why: "the arms are squeezed"}
      pick up:  {grasp: [handles], free: [], why: "the arms are the grip"}
      lift:     {grasp: [handles], free: [], why: "the arms are the grip"}
      handover: {grasp: [head], free: [handles], why: "the receiver takes the arms"}
  hammer:
    parts: [handle_end, handle_neck, head]
    tasks:
      hammer:    {grasp: [handle_end], free: [head], why: "held far from the head for a long lever; the face must hit the nail"}
      pound:     {grasp: [handle_end], free: [head], why: "the swing needs the grip at the end of the handle"}
      tenderize: {grasp: [handle_end], free: [head], why: "the face beats the meat; grip at the end"}
      pick up:   {grasp: [handle_end, handle_neck], free: [], why: "anywhere on the handle"}
      lift:      {grasp: [handle_neck], free: [], why: "the neck is near the centre of mass of the heavy head"}
      handover:  {grasp: [head], free: [handle_end, handle_neck], why: "the receiver takes the handle"}
  screwdriver:
    parts: [handle, shaft]
    tasks:
      screw:    {grasp: [handle], free: [shaft], why: "the handle is turned; the tip must reach the screw"}
      open:     {grasp: [handle], free: [shaft], why: "the tip pries a paint-can lid open"}
      poke:     {grasp: [handle], free: [shaft], why: "the shaft pokes"}
      stab:     {grasp: [handle], free: [shaft], why: "the shaft pierces"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [shaft], free: [handle], why: "the receiver takes the handle"}
  trowel:
    parts: [handle, head]
    tasks:
      dig:      {grasp: [handle], free: [head], why: "the blade goes into the soil"}
      scoop:    {grasp: [handle], free: [head], why: "the dished blade scoops soil"}
      till:     {grasp: [handle], free: [head], why: "the blade loosens the soil"}
      scrape:   {grasp: [handle], free: [head], why: "the blade's edge scrapes"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle"}
  tiller fork:
    parts: [handle, head]
    tasks:
      till:     {grasp: [handle], free: [head], why: "the tines loosen the soil"}
      dig:      {grasp: [handle], free: [head], why: "the tines dig in"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle"}
  flashlight:
    parts: [body, head]
    tasks:
      turn on:  {grasp: [body], free: [head], why: "the switch is on the barrel; the lens must not be covered"}
      pick up:  {grasp: [body], free: [], why: "the barrel is the grip"}
      lift:     {grasp: [body], free: [], why: "the barrel is the grip"}
      handover: {grasp: [head], free: [body], why: "the receiver takes the barrel"}
  hair straightener:
    parts: [handle, plates]
    tasks:
      straighten: {grasp: [handle], free: [plates], why: "the hot plates close on the hair"}
      curl:       {grasp: [handle], free: [plates], why: "the hair is wound over the hot plates"}
      flatten:    {grasp: [handle], free: [plates], why: "the plates press the hair flat"}
      turn on:    {grasp: [handle], free: [plates], why: "the switch is on the handle; the plates may be hot"}
      pick up:    {grasp: [handle], free: [plates], why: "never hold the plates, they may be hot"}
      lift:       {grasp: [handle], free: [plates], why: "never hold the plates, they may be hot"}
      handover:   {grasp: [handle], free: [plates], why: "the plates may be hot, so the robot holds the rear of the handle and the receiver takes the front of it"}
  coat hanger:
    parts: [hook, frame]
    tasks:
      hang:     {grasp: [frame], free: [hook], why: "the hook must go over the rail"}
      pick up:  {grasp: [hook, frame], free: [], why: "hook or frame hold"}
      lift:     {grasp: [hook], free: [], why: "a hanger is carried by its hook"}
      handover: {grasp: [frame], free: [hook], why: "the receiver takes the hook"}
  backscratcher:
    parts: [handle, head]
    tasks:
      scratch:  {grasp: [handle], free: [head], why: "the claw scratches; the long handle reaches the back"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [head], free: [handle], why: "the receiver takes the handle"}
  paint roller:
    parts: [handle, frame, roller]
    tasks:
      paint:    {grasp: [handle], free: [roller], why: "the roller must be free to roll paint on"}
      roll:     {grasp: [handle], free: [roller], why: "the roller rolls"}
      pick up:  {grasp: [handle], free: [roller], why: "the cover may be wet with paint"}
      lift:     {grasp: [handle], free: [roller], why: "the cover may be wet with paint"}
      handover: {grasp: [frame], free: [handle, roller], why: "the receiver takes the handle; the wet roller stays free"}
  lint roller:
    parts: [handle, frame, roller]
    tasks:
      roll:     {grasp: [handle], free: [roller], why: "the sticky roll rolls over the cloth"}
      clean:    {grasp: [handle], free: [roller], why: "the sticky roll picks up the lint"}
      pick up:  {grasp: [handle], free: [roller], why: "the roll is sticky"}
      lift:     {grasp: [handle], free: [roller], why: "the roll is sticky"}
      handover: {grasp: [frame], free: [handle, roller], why: "the receiver takes the handle; the sticky roll stays free"}
  clamp:
    parts: [handles, jaws]
    tasks:
      clip:     {grasp: [handles], free: [jaws], why: "squeezing the handles opens the jaws onto the work"}
      squeeze:  {grasp: [handles], free: [jaws], why: "the handles are squeezed"}
      pick up:  {grasp: [handles], free: [], why: "the handles are the grip"}
      lift:     {grasp: [handles], free: [], why: "the handles are the grip"}
      handover: {grasp: [jaws], free: [handles], why: "the receiver takes the handles"}
  charger:
    parts: [body, prongs]
    tasks:
      plug in:  {grasp: [body], free: [prongs], why: "the prongs go into the socket"}
      pick up:  {grasp: [body], free: [], why: "the body is the grip"}
      lift:     {grasp: [body], free: [], why: "the body is the grip"}
      handover: {grasp: [body], free: [prongs], why: "the robot holds the back of the body; the receiver needs the prongs free to plug it in"}
  book:
    parts: [cover, pages]
    tasks:
      open:     {grasp: [cover], free: [pages], why: "the front board is lifted; the pages fall open"}
      flatten:  {grasp: [cover], free: [], why: "a heavy book presses paper or flowers flat, placed by its cover"}
      pick up:  {grasp: [cover, pages], free: [], why: "a closed book is held across its thickness"}
      lift:     {grasp: [cover, pages], free: [], why: "a closed book is held across its thickness"}
      handover: {grasp: [cover, pages], free: [], why: "the robot holds one edge; the receiver takes the other"}
  scrub brush:
    parts: [block, bristles]
    tasks:
      scrub:    {grasp: [block], free: [bristles], why: "the bristles scrub the surface"}
      brush:    {grasp: [block], free: [bristles], why: "the bristles brush"}
      clean:    {grasp: [block], free: [bristles], why: "the bristles clean"}
      sweep:    {grasp: [block], free: [bristles], why: "the bristles sweep crumbs together"}
      dust:     {grasp: [block], free: [bristles], why: "the bristles brush the dust off"}
      scratch:  {grasp: [block], free: [bristles], why: "stiff bristles scratch off dried dirt"}
      pick up:  {grasp: [block], free: [], why: "the block is the grip"}
      lift:     {grasp: [block], free: [], why: "the block is the grip"}
      handover: {grasp: [block], free: [], why: "the block is the only grip; the robot holds one end, the receiver the other"}
  bottlebrush:
    parts: [handle, bristles]
    tasks:
      clean:    {grasp: [handle], free: [bristles], why: "the bristle head goes into the bottle"}
      scrub:    {grasp: [handle], free: [bristles], why: "the bristles scrub the inside"}
      brush:    {grasp: [handle], free: [bristles], why: "the bristles brush"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bristles], free: [handle], why: "the receiver takes the handle"}
  basting brush:
    parts: [handle, bristles]
    tasks:
      brush:    {grasp: [handle], free: [bristles], why: "the bristles spread the glaze"}
      paint:    {grasp: [handle], free: [bristles], why: "the bristles paint the sauce on"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [bristles], free: [handle], why: "the receiver takes the handle"}
  sponge:
    parts: [sponge, scrub_pad]
    tasks:
      clean:    {grasp: [sponge], free: [scrub_pad], why: "the scouring side faces the surface"}
      scrub:    {grasp: [sponge], free: [scrub_pad], why: "the scouring side scrubs"}
      squeeze:  {grasp: [sponge, scrub_pad], free: [], why: "squeezing water out presses across the whole thickness"}
      dust:     {grasp: [sponge], free: [scrub_pad], why: "a damp sponge wipes dust"}
      pick up:  {grasp: [sponge, scrub_pad], free: [], why: "held across its thickness"}
      lift:     {grasp: [sponge, scrub_pad], free: [], why: "held across its thickness"}
      handover: {grasp: [sponge, scrub_pad], free: [], why: "the robot holds one end, the receiver the other"}
  dustcloth:
    parts: [cloth]
    tasks:
      dust:     {grasp: [cloth], free: [], why: "the cloth is the only part"}
      clean:    {grasp: [cloth], free: [], why: "the cloth is the only part"}
      pick up:  {grasp: [cloth], free: [], why: "the cloth is the only part"}
      lift:     {grasp: [cloth], free: [], why: "the cloth is the only part"}
      handover: {grasp: [cloth], free: [], why: "the robot holds one edge, the receiver the other"}
  squeegee:
    parts: [handle, blade]
    tasks:
      squeegee: {grasp: [handle], free: [blade], why: "the rubber blade wipes the glass"}
      clean:    {grasp: [handle], free: [blade], why: "the blade pulls water off"}
      sweep:    {grasp: [handle], free: [blade], why: "the blade pushes water or crumbs along the floor or table"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [handle], free: [blade], why: "the robot holds the end of the handle; the receiver takes it nearer the channel"}
  scraper:
    parts: [handle, blade]
    tasks:
      scrape:   {grasp: [handle], free: [blade], why: "the blade's edge scrapes"}
      squeegee: {grasp: [handle], free: [blade], why: "a wide blade drags liquid off a flat surface"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle is the grip"}
      handover: {grasp: [blade], free: [handle], why: "the receiver takes the handle; the giver holds the flat blade"}
  dustpan:
    parts: [handle, pan]
    tasks:
      sweep:    {grasp: [handle], free: [pan], why: "the pan's lip lies on the floor to take the sweepings"}
      scoop:    {grasp: [handle], free: [pan], why: "the pan scoops"}
      pick up:  {grasp: [handle], free: [], why: "the handle is the grip"}
      lift:     {grasp: [handle], free: [], why: "the handle carries a full pan level"}
      handover: {grasp: [pan], free: [handle], why: "the receiver takes the handle"}
